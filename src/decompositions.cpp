// Part of the Riccati stack compiled once, in four units that compile in parallel: for
// tfc's own programs (CMake target tfc_riccati) and, installed, for a consumer's
// (tfc::riccati, cmake/tfcConfig.cmake.in). Units that link it are built with
// TFC_PRECOMPILED_RICCATI and do not instantiate the stack (include/tfc/linalg/care.hpp).
// This unit: the dynamic-size Eigen decompositions and the block swaps of the ordered forms.
#define TFC_INSTANTIATE_DECOMPOSITIONS
#include <tfc/linalg/ordered_qz.hpp>

template class Eigen::RealSchur<Eigen::MatrixXd>;
template class Eigen::RealQZ<Eigen::MatrixXd>;
template class Eigen::EigenSolver<Eigen::MatrixXd>;
template bool tfc::detail::swap_schur_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::Index,
                                                              Eigen::Index, Eigen::Index);
template bool tfc::detail::swap_qz_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::MatrixXd&,
                                                           Eigen::MatrixXd&, Eigen::Index, Eigen::Index, Eigen::Index);
