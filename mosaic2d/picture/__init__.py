"""Mosaics of a picture: the image as a domain, tile colours from its pixels, quality figures, stone textures."""
