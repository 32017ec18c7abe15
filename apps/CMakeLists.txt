add_executable(lqr_designs lqr_designs.cpp)
target_link_libraries(lqr_designs PRIVATE tfc::tfc tfc_build_flags)
install(TARGETS lqr_designs)
