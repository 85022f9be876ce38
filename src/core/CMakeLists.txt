# The model: its parameters and state, the Simulation's step (kernels/), the initial condition.
# Also what every command prints alike: numbers and clock times in messages, the progress line.
shoal_library(shoal_core simulation.cpp initial_condition.cpp version.cpp text.cpp progress_line.cpp)
target_link_libraries(shoal_core PUBLIC shoal_neighbours Kokkos::kokkos)
target_compile_definitions(shoal_core PRIVATE SHOAL_VERSION_STRING="${PROJECT_VERSION}")
