# cases/: the scenes' own C++ (what a case file cannot say): comparisons with references.
add_library(sph_cases STATIC scenes.cpp)
target_link_libraries(sph_cases PUBLIC sph_sim sph_io PRIVATE fmt::fmt sph_warnings)
