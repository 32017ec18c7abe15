# An outside project: finds the installed tfc and links tfc::tfc, nothing else.
cmake_minimum_required(VERSION 3.16)
project(tfc_consumer LANGUAGES CXX)
find_package(tfc 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tfc::tfc)
