"""Files in and out: layout files, SVG and raster input, pictures of layouts, atomic writes."""
