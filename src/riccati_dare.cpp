// Part of the Riccati stack compiled once, in four units that compile in parallel: for
// tfc's own programs (CMake target tfc_riccati) and, installed, for a consumer's
// (tfc::riccati, cmake/tfcConfig.cmake.in). Units that link it are built with
// TFC_PRECOMPILED_RICCATI and do not instantiate the stack (include/tfc/linalg/care.hpp).
// This unit: the DARE solver.
#define TFC_INSTANTIATE_RICCATI
#define TFC_RICCATI_UNIT_DARE
#include <tfc/linalg/dare_solver.hpp>

template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::dare_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
