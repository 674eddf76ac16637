# The executor: the threads of one run (docs/cli.md, --threads). Depends on nothing of
# the engine; every module that computes in parallel takes an Executor from its caller.
find_package(Threads REQUIRED)
add_library(mountscreen_exec executor.cpp)
target_include_directories(mountscreen_exec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_exec PUBLIC Threads::Threads PRIVATE mountscreen_options)
