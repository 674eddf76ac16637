# The HTML report. Its charts are Vega-Lite specifications (chart_specs.mjs) compiled
# to Vega at build time (compile_charts.mjs, with node and the pinned vega-lite), so a
# report carries and parses only the Vega runtime: the pinned minified builds of vega
# and vega-embed (web/package-lock.json, installed into web/node_modules by
# scripts/install-report-web.sh) and the compiled charts are embedded into the
# library at build time, so a report is one file that needs no network. So is the
# scatterplots' point painter, WebAssembly assembled from cloud.wat with the pinned wabt
# (compile_kernel.mjs).
# The text, JSON and table renderings (what screen, compare and tune print, and the
# --explain table) need no web assets and are built in either case.
set(REPORT_TEXT_SOURCES screen_text.cpp tune_text.cpp explain_table.cpp discovery_text.cpp)
if(NOT MOUNTSCREEN_BUILD_REPORT)
  # Configured without the report (no Node.js needed): the same library with assets
  # that stop every --report with report-not-built (docs/errors.md).
  add_library(mountscreen_report report.cpp report_page.cpp report_unavailable.cpp ${REPORT_TEXT_SOURCES})
  target_include_directories(mountscreen_report PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mountscreen_report
    PUBLIC mountscreen_screen mountscreen_discover
    PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)
  return()
endif()

set(REPORT_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules)
set(REPORT_JS
  ${REPORT_WEB_DIR}/vega/build/vega.min.js
  ${REPORT_WEB_DIR}/vega-embed/build/vega-embed.min.js)
set(REPORT_VEGA_LITE ${REPORT_WEB_DIR}/vega-lite/build/vega-lite.js)
foreach(js IN LISTS REPORT_JS REPORT_VEGA_LITE)
  if(NOT EXISTS ${js})
    message(FATAL_ERROR
      "mountscreen_report: ${js} is missing.\n"
      "The report inlines the pinned Vega libraries and compiles its charts with the\n"
      "pinned Vega-Lite; install them with\n"
      "  bash scripts/install-report-web.sh\n"
      "(scripts/install-deps.sh runs it too), then configure again; or configure with\n"
      "-DMOUNTSCREEN_BUILD_REPORT=OFF to build without the report.")
  endif()
endforeach()
find_program(MOUNTSCREEN_NODE node)
if(NOT MOUNTSCREEN_NODE)
  message(FATAL_ERROR
    "mountscreen_report: node (Node.js) not found.\n"
    "The report's charts are compiled from Vega-Lite to Vega at build time with node;\n"
    "install it with scripts/install-deps.sh (Debian package nodejs), or pass\n"
    "-DMOUNTSCREEN_NODE=/path/to/node, or configure with -DMOUNTSCREEN_BUILD_REPORT=OFF\n"
    "to build without the report.")
endif()

set(REPORT_CHARTS_JSON ${CMAKE_CURRENT_BINARY_DIR}/report_charts.json)
add_custom_command(
  OUTPUT ${REPORT_CHARTS_JSON}
  COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/compile_charts.mjs ${REPORT_CHARTS_JSON}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_charts.mjs ${CMAKE_CURRENT_SOURCE_DIR}/chart_specs.mjs
          ${REPORT_VEGA_LITE}
  COMMENT "Compiling the report's Vega-Lite charts to Vega"
  VERBATIM)

# The scatterplots' point cloud painter (cloud.wat), assembled with the pinned wabt.
set(REPORT_WABT ${REPORT_WEB_DIR}/wabt/index.js)
if(NOT EXISTS ${REPORT_WABT})
  message(FATAL_ERROR
    "mountscreen_report: ${REPORT_WABT} is missing.\n"
    "The report's point cloud painter is assembled with the pinned wabt; install it with\n"
    "  bash scripts/install-report-web.sh\n"
    "then configure again.")
endif()
set(REPORT_KERNEL_B64 ${CMAKE_CURRENT_BINARY_DIR}/cloud.wasm.b64)
add_custom_command(
  OUTPUT ${REPORT_KERNEL_B64}
  COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/compile_kernel.mjs ${REPORT_KERNEL_B64}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_kernel.mjs ${CMAKE_CURRENT_SOURCE_DIR}/cloud.wat ${REPORT_WABT}
  COMMENT "Assembling the report's point cloud painter (WebAssembly)"
  VERBATIM)

# OUT.cpp defining the function FUNCTION of report_assets.hpp over the files INPUTS.
function(report_embed out function comment)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} "-DINPUTS=${ARGN}" -DFUNCTION=${function}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
    COMMENT "${comment}"
    VERBATIM)
endfunction()
# The libraries as ASCII (ascii_scripts.mjs says why).
set(REPORT_JS_ASCII)
foreach(js IN LISTS REPORT_JS)
  get_filename_component(name ${js} NAME)
  list(APPEND REPORT_JS_ASCII ${CMAKE_CURRENT_BINARY_DIR}/ascii/${name})
endforeach()
add_custom_command(
  OUTPUT ${REPORT_JS_ASCII}
  COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/ascii_scripts.mjs ${CMAKE_CURRENT_BINARY_DIR}/ascii ${REPORT_JS}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ascii_scripts.mjs ${REPORT_JS}
  COMMENT "Escaping the non-ASCII characters of the Vega libraries"
  VERBATIM)

set(REPORT_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
set(REPORT_CHARTS_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_charts.cpp)
report_embed(${REPORT_ASSETS_CPP} scripts "Embedding the Vega libraries into the report" ${REPORT_JS_ASCII})
report_embed(${REPORT_CHARTS_CPP} chart_templates "Embedding the compiled charts into the report" ${REPORT_CHARTS_JSON})
set(REPORT_KERNEL_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_kernel.cpp)
report_embed(${REPORT_KERNEL_CPP} cloud_kernel "Embedding the point cloud painter into the report" ${REPORT_KERNEL_B64})

add_library(mountscreen_report report.cpp report_page.cpp discovery_report.cpp ${REPORT_TEXT_SOURCES} ${REPORT_ASSETS_CPP} ${REPORT_CHARTS_CPP} ${REPORT_KERNEL_CPP})
target_include_directories(mountscreen_report PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mountscreen_report
  PUBLIC mountscreen_screen mountscreen_discover
  PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)
