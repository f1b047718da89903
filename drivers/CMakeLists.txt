# One subfolder per device; each adds its own targets.
doa_add_subdirectories()
