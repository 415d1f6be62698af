"""Surface mosaics: meshes, tangent charts and the surface domain for the shared engine."""

from .barriers import (
    barrier_segments,
    boundary_edges,
    boundary_loops,
    feature_edges,
    sample_segments,
)
from .curvature import principal_curvature
from .directions import direction_field
from .domain import SurfaceDomain, load_surface
from .colour import palette_colours
from .export import write_glb
from .mesh import closest_point, interpolate, load_mesh, mesh_report, smooth_normals
from .render import render, write_png
from .sampling import initial_points
from .sizing import density, desired_tile_size
