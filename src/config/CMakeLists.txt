# Config files: a run's [run] and an analysis's [analyze] tables, read and written back.
shoal_library(shoal_config config.cpp)
target_link_libraries(shoal_config PUBLIC shoal_run shoal_analyze tomlplusplus::tomlplusplus
                      PRIVATE shoal_io)
shoal_host_only(config.cpp)
shoal_fuzzed(config.cpp)
