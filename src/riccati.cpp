// The Riccati stack (CARE and DARE solvers, ordered Schur form, Lyapunov solver, PBH and rank
// tests), compiled once for tfc's own tests, programs and benchmarks: they are built with
// TFC_PRECOMPILED_RICCATI and link this unit (CMake target tfc_riccati) instead of
// instantiating the stack in every translation unit.
#define TFC_INSTANTIATE_RICCATI
#include <tfc/linalg/care_solver.hpp>
#include <tfc/linalg/dare_solver.hpp>

template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::care_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
template tfc::RiccatiResult<double, Eigen::Dynamic> tfc::detail::dare_solve<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&,
    const tfc::detail::DynamicMatrix<double>&, const tfc::RiccatiOptions&);
template std::vector<tfc::UncontrollableMode<double>> tfc::detail::uncontrollable_modes<double>(
    const tfc::detail::DynamicMatrix<double>&, const tfc::detail::DynamicMatrix<double>&, bool,
    double);
template Eigen::Index tfc::detail::numerical_rank<double>(const tfc::detail::DynamicMatrix<double>&,
                                                          double);
