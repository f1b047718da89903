# Unit and integration tests, one folder per module; each adds its binaries with doa_test().
doa_add_subdirectories()
