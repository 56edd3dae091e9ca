# nn_distributed: the processes of a data-parallel run, over OpenMPI when it is found (MWAE_MPI),
# else one process (docs/distributed.md).
add_library(nn_distributed STATIC communicator.cpp)
target_include_directories(nn_distributed PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nn_distributed PUBLIC fmt::fmt)
if(MWAE_HAVE_MPI)
  target_compile_definitions(nn_distributed PRIVATE MWAE_HAVE_MPI)
  target_link_libraries(nn_distributed PRIVATE MPI::MPI_CXX)
endif()
