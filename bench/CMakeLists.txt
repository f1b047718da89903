# One subfolder per component; each adds its own targets.
doa_add_subdirectories()
