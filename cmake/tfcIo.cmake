# tfc::io: scenario files (toml++), command line (CLI11), JSON (nlohmann), plots
# (gnuplot-iostream with Boost.Iostreams), the HDF5 output (serial libhdf5). Kept out of the core target so that a
# user of tfc::lqr needs nothing but Eigen.
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.71 REQUIRED COMPONENTS iostreams system filesystem)
find_path(GNUPLOT_IOSTREAM_INCLUDE_DIR gnuplot-iostream.h REQUIRED)
# The serial HDF5 by name: hdf5.pc may point to an MPI build (an alternative on Debian).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TFC_HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)
add_library(tfc_io INTERFACE)
add_library(tfc::io ALIAS tfc_io)
target_include_directories(tfc_io SYSTEM INTERFACE ${GNUPLOT_IOSTREAM_INCLUDE_DIR})
target_link_libraries(tfc_io INTERFACE tfc::sim tomlplusplus::tomlplusplus CLI11::CLI11
  nlohmann_json::nlohmann_json Boost::iostreams Boost::system Boost::filesystem PkgConfig::TFC_HDF5)
