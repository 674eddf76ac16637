# The `screen` subcommands, run as a user would (the binary, its exit code, stdout).
set(CLI_TEST_LIBS mountscreen_io nlohmann_json::nlohmann_json)
foreach(t inspect_command convert_command one_setup check_command tune_command rank_command suggest_command)
  mountscreen_add_test(${t}_test SOURCES ${t}_test.cpp LIBS ${CLI_TEST_LIBS} mountscreen_test_support RUNS_SCREEN)
endforeach()
