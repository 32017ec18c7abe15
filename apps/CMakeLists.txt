add_executable(lqr_designs lqr_designs.cpp)
target_link_libraries(lqr_designs PRIVATE tfc::tfc tfc_riccati tfc_build_flags)

add_executable(formation_sim formation_sim.cpp)
target_link_libraries(formation_sim PRIVATE tfc_scenarios tfc_paths tfc_build_flags)
target_compile_definitions(formation_sim PRIVATE TFC_VERSION="${PROJECT_VERSION}")

install(TARGETS lqr_designs formation_sim)
