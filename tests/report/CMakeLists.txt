# The HTML report opened in headless Chromium (check_report.mjs): charts rendered,
# table numbers equal to the JSON report, no console error or network request, and a
# screenshot (build/<preset>/tests/report/*.png) for a person to look at.
# Needs node, Debian's chromium and engine/report/web/node_modules
# (scripts/install-deps.sh installs all three).
if(NOT MOUNTSCREEN_BUILD_REPORT)
  return()  # configured without the report: nothing to open
endif()
find_program(MOUNTSCREEN_NODE node)
if(NOT MOUNTSCREEN_NODE)
  message(WARNING "node not found: the report tests are not registered (run scripts/install-deps.sh)")
  return()
endif()
set(out ${CMAKE_CURRENT_BINARY_DIR})
set(data ${out}/report-small.parquet)
set(check ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_report.mjs --screen $<TARGET_FILE:screen> --out ${out})

add_test(NAME report_dataset
  COMMAND screen generate ${PROJECT_SOURCE_DIR}/datasets/nominal.toml -n 5000 --threads 2 -o ${data} -q)
set_tests_properties(report_dataset PROPERTIES FIXTURES_SETUP report_data LABELS report)

add_test(NAME report_single
  COMMAND ${check} --name single --histograms 1 --scatterplots 1 -- run rules/benchmark.req ${data})
add_test(NAME report_compare
  COMMAND ${check} --name compare --histograms 2 --scatterplots 2
          -- compare rules/benchmark.req rules/new.req ${data} --limit-from rules/benchmark.req)
add_test(NAME report_scatter_option
  COMMAND ${check} --name scatter --histograms 2 --scatterplots 4
          -- compare rules/benchmark.req rules/new.req ${data} --limit 360
             --scatter "Gamma[5][1][5],EA_CG_z" --scatter "Coupling[TX][RY],EA_CG_z")
# Sampling: fewer points than rows, so the stratified note and its budget are exercised.
add_test(NAME report_sampled
  COMMAND ${check} --name sampled --histograms 1 --scatterplots 1 -- run rules/new.req ${data} --report-max-points 1000)
# A high-density screen (devicePixelRatio 2): the point image in device pixels.
add_test(NAME report_hidpi
  COMMAND ${check} --name hidpi --histograms 2 --scatterplots 2 --dpr 2
          -- compare rules/benchmark.req rules/new.req ${data} --limit-from rules/benchmark.req)
# No WebAssembly in the browser: the point painter's JavaScript fallback, the same checks.
add_test(NAME report_nowasm
  COMMAND ${check} --name nowasm --histograms 2 --scatterplots 2 --no-wasm 1
          -- compare rules/benchmark.req rules/new.req ${data} --limit-from rules/benchmark.req)
set_tests_properties(report_single report_compare report_scatter_option report_sampled report_hidpi report_nowasm PROPERTIES
  FIXTURES_REQUIRED report_data LABELS report WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT 120)
# The build step that writes the inlined libraries as ASCII: same meaning, or a stop.
add_test(NAME report_ascii_scripts COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/ascii_scripts_test.mjs)
set_tests_properties(report_ascii_scripts PROPERTIES LABELS report)
