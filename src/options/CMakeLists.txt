# The options model: one description of every command's options (help, command line, config
# keys, ranges), and the one TOML reader.
shoal_library(shoal_options option.cpp toml.cpp)
target_link_libraries(shoal_options PUBLIC shoal_core tomlplusplus::tomlplusplus)
shoal_host_only(toml.cpp)
shoal_fuzzed(option.cpp toml.cpp)
