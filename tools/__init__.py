"""Developer scripts of the repository (not installed): the README's generated tables, the report's browser check."""
