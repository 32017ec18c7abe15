// Part of the Riccati stack compiled once for tfc's own tests, programs and benchmarks
// (CMake target tfc_riccati, four units that compile in parallel): they are built with
// TFC_PRECOMPILED_RICCATI and link these units instead of instantiating the stack in every
// translation unit (include/tfc/linalg/care.hpp, docs/development.md).
// This unit: the DARE solver.
#define TFC_INSTANTIATE_RICCATI
#include <tfc/linalg/dare_solver.hpp>

template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::dare_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
