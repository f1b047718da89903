# The libtorch DOA model (shared with nn/train) and the golden generator; native only.
if(NOT DOA_HAVE_TORCH)
  return()
endif()
# Two TUs include libtorch's headers (slow to compile on this machine); the rest does not.
doa_library(NAME doa_torch_model SOURCES doa_torch_model.cc golden.cc
  PUBLIC_DEPS doa::nn ${TORCH_LIBRARIES})
doa_executable(NAME doa-nn-golden SOURCES golden_main.cc DEPS doa::torch_model doa::command_line)
