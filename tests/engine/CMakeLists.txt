add_library(mountscreen_test_support INTERFACE)
target_include_directories(mountscreen_test_support INTERFACE ${PROJECT_SOURCE_DIR})

mountscreen_add_test(executor_test SOURCES exec/executor_test.cpp LIBS mountscreen_exec mountscreen_test_support)

mountscreen_add_test(reducer_test SOURCES dist/reducer_test.cpp LIBS mountscreen_dist)
mountscreen_add_test(launch_env_test SOURCES dist/launch_env_test.cpp LIBS mountscreen_dist)

mountscreen_add_test(diagnostic_test SOURCES diag/diagnostic_test.cpp LIBS mountscreen_diag)
mountscreen_add_test(suggest_test SOURCES diag/suggest_test.cpp LIBS mountscreen_diag)

mountscreen_add_test(setup_test SOURCES model/setup_test.cpp LIBS mountscreen_model mountscreen_test_support)
mountscreen_add_test(setup_file_test SOURCES model/setup_file_test.cpp LIBS mountscreen_model mountscreen_test_support)
mountscreen_add_test(assembly_test SOURCES model/assembly_test.cpp LIBS mountscreen_model mountscreen_test_support)

mountscreen_add_test(real_modes_test SOURCES modal/real_modes_test.cpp LIBS mountscreen_modal mountscreen_test_support)
mountscreen_add_test(naming_test SOURCES modal/naming_test.cpp LIBS mountscreen_modal)
mountscreen_add_test(participation_test SOURCES modal/participation_test.cpp LIBS mountscreen_modal mountscreen_test_support)
mountscreen_add_test(damped_modes_test SOURCES modal/damped_modes_test.cpp LIBS mountscreen_modal mountscreen_test_support)

mountscreen_add_test(elastic_axis_test SOURCES axes/elastic_axis_test.cpp LIBS mountscreen_axes mountscreen_analysis mountscreen_test_support)

mountscreen_add_test(force_test SOURCES response/force_test.cpp LIBS mountscreen_response mountscreen_analysis mountscreen_test_support)
mountscreen_add_test(vdv_exact_test SOURCES response/vdv_exact_test.cpp LIBS mountscreen_response mountscreen_analysis mountscreen_test_support)
mountscreen_add_test(time_stepping_test SOURCES response/time_stepping_test.cpp LIBS mountscreen_response mountscreen_analysis mountscreen_test_support)

mountscreen_add_test(analysis_test SOURCES analysis/analysis_test.cpp LIBS mountscreen_analysis mountscreen_test_support)
mountscreen_add_test(quantities_test SOURCES analysis/quantities_test.cpp LIBS mountscreen_analysis)
mountscreen_add_test(allocation_test SOURCES analysis/allocation_test.cpp LIBS mountscreen_analysis mountscreen_test_support)

mountscreen_add_test(analyze_command_test SOURCES cli/analyze_command_test.cpp
  LIBS mountscreen_analysis mountscreen_test_support nlohmann_json::nlohmann_json LABELS cli RUNS_SCREEN)

mountscreen_add_test(main_test SOURCES cli/main_test.cpp LIBS mountscreen_test_support LABELS cli RUNS_SCREEN)

mountscreen_add_test(schema_command_test SOURCES cli/schema_command_test.cpp
  LIBS mountscreen_analysis nlohmann_json::nlohmann_json LABELS cli RUNS_SCREEN)

mountscreen_add_test(counter_rng_test SOURCES sampling/counter_rng_test.cpp LIBS mountscreen_sampling)
mountscreen_add_test(design_test SOURCES sampling/design_test.cpp LIBS mountscreen_sampling mountscreen_test_support)

mountscreen_add_test(generator_test SOURCES generate/generator_test.cpp
  LIBS mountscreen_generate mountscreen_test_support nlohmann_json::nlohmann_json)
mountscreen_add_test(parts_test SOURCES generate/parts_test.cpp
  LIBS mountscreen_generate mountscreen_test_support)
mountscreen_add_test(generate_command_test SOURCES cli/generate_command_test.cpp
  LIBS mountscreen_test_support nlohmann_json::nlohmann_json LABELS cli RUNS_SCREEN)

add_subdirectory(io)
add_subdirectory(cli)

mountscreen_add_test(binder_test SOURCES expr/binder_test.cpp LIBS mountscreen_expr mountscreen_grammar)
mountscreen_add_test(program_test SOURCES expr/program_test.cpp LIBS mountscreen_expr mountscreen_test_support)
# The same tests against each compiled variant of the block kernel on its own
# (engine/expr/vector_clones.hpp), not the one chosen at load time: program.cpp built
# again without clones, for the baseline ISA and with -mavx2; its objects come before
# mountscreen_expr's, whose program.cpp is then not linked.
foreach(isa baseline avx2)
  add_library(program_${isa}_kernel OBJECT ${PROJECT_SOURCE_DIR}/engine/expr/program.cpp)
  target_link_libraries(program_${isa}_kernel PRIVATE mountscreen_expr mountscreen_options)
  target_compile_definitions(program_${isa}_kernel PRIVATE MS_NO_VECTOR_CLONES)
  mountscreen_add_test(program_${isa}_test SOURCES expr/program_test.cpp
                       $<TARGET_OBJECTS:program_${isa}_kernel>
                       LIBS mountscreen_expr mountscreen_test_support)
endforeach()
target_compile_options(program_avx2_kernel PRIVATE -mavx2)
target_compile_definitions(program_avx2_test PRIVATE MS_TEST_AVX2_KERNEL)
mountscreen_add_test(ranges_test SOURCES expr/ranges_test.cpp LIBS mountscreen_expr mountscreen_test_support)
mountscreen_add_test(evaluation_test SOURCES screen/evaluation_test.cpp LIBS mountscreen_screen mountscreen_test_support)
mountscreen_add_test(metrics_test SOURCES screen/metrics_test.cpp LIBS mountscreen_screen)
mountscreen_add_test(breakpoints_test SOURCES screen/breakpoints_test.cpp LIBS mountscreen_screen mountscreen_test_support)
mountscreen_add_test(tune_test SOURCES screen/tune_test.cpp LIBS mountscreen_report mountscreen_test_support)
mountscreen_add_test(screening_test SOURCES screen/screening_test.cpp LIBS mountscreen_report mountscreen_test_support)
mountscreen_add_test(request_test SOURCES screen/request_test.cpp LIBS mountscreen_screen mountscreen_test_support)
mountscreen_add_test(metric_bins_test SOURCES screen/metric_bins_test.cpp LIBS mountscreen_screen)
mountscreen_add_test(scan_pipeline_test SOURCES screen/scan_pipeline_test.cpp LIBS mountscreen_screen mountscreen_test_support)
mountscreen_add_test(screen_command_test SOURCES cli/screen_command_test.cpp
  LIBS mountscreen_io mountscreen_test_support nlohmann_json::nlohmann_json LABELS cli RUNS_SCREEN)
# Without the report, --report must stop with report-not-built.
target_compile_definitions(screen_command_test PRIVATE
  MOUNTSCREEN_HAVE_REPORT=$<BOOL:${MOUNTSCREEN_BUILD_REPORT}>)
mountscreen_add_test(golden_rules_test SOURCES screen/golden_rules_test.cpp
  LIBS mountscreen_report mountscreen_test_support nlohmann_json::nlohmann_json RUNS_SCREEN)

if(MOUNTSCREEN_BUILD_REPORT)
  mountscreen_add_test(report_test SOURCES report/report_test.cpp
    LIBS mountscreen_report mountscreen_test_support nlohmann_json::nlohmann_json LABELS report)
endif()

mountscreen_add_test(discover_row_order_test SOURCES discover/row_order_test.cpp LIBS mountscreen_discover)
mountscreen_add_test(discover_rank_test SOURCES discover/rank_test.cpp LIBS mountscreen_discover mountscreen_test_support)
mountscreen_add_test(discover_suggest_test SOURCES discover/suggest_test.cpp LIBS mountscreen_discover mountscreen_test_support)
