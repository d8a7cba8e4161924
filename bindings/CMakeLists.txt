find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR)
  # A plain CMake build finds the pybind11 that pip installed.
  execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                  OUTPUT_VARIABLE _miso_pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _miso_pybind11_rc ERROR_QUIET)
  if(_miso_pybind11_rc EQUAL 0)
    set(pybind11_DIR ${_miso_pybind11_dir} CACHE PATH "pybind11 CMake directory" FORCE)
  endif()
endif()
find_package(pybind11 CONFIG REQUIRED)

file(GLOB MISO_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${MISO_BINDING_SOURCES})
target_link_libraries(_core PRIVATE miso::miso)
target_compile_definitions(_core PRIVATE MISO_VERSION_STRING="${PROJECT_VERSION}")
# The CEC kernels: one source of their own, compiled without LTO (whose unit-wide inlining limits
# would otherwise decide what is inlined into them) and with FMA contraction as GCC's default
# (the kernels' bits are defined with it, whatever -std the build uses). The other sources see
# only their declarations.
target_compile_definitions(_core PRIVATE MISO_CEC_KERNELS_EXTERN)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cec_kernels.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-lto;-ffp-contract=fast")
endif()

if(SKBUILD)
  install(TARGETS _core DESTINATION miso_cpp)
  if(EXISTS "${MISO_DATA_SOURCE_DIR}")
    install(DIRECTORY ${MISO_DATA_SOURCE_DIR}/ DESTINATION miso_cpp/data)
  endif()
else()
  # Developer build: put the extension next to the Python sources so that
  # PYTHONPATH=python finds it (the file is ignored by git).
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_SOURCE_DIR}/python/miso_cpp)
endif()
