# The HTML report. Its charts are drawn by Vega-Lite; the pinned minified builds of
# vega, vega-lite and vega-embed (web/package-lock.json, installed into
# web/node_modules by scripts/install-report-web.sh) are embedded into the library at
# build time, so a report is one file that needs no network.
set(REPORT_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules)
set(REPORT_JS
  ${REPORT_WEB_DIR}/vega/build/vega.min.js
  ${REPORT_WEB_DIR}/vega-lite/build/vega-lite.min.js
  ${REPORT_WEB_DIR}/vega-embed/build/vega-embed.min.js)
foreach(js IN LISTS REPORT_JS)
  if(NOT EXISTS ${js})
    message(FATAL_ERROR
      "mountscreen_report: ${js} is missing.\n"
      "The report inlines the pinned Vega-Lite libraries; install them with\n"
      "  bash scripts/install-report-web.sh\n"
      "(scripts/install-deps.sh runs it too), then configure again.")
  endif()
endforeach()

set(REPORT_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
add_custom_command(
  OUTPUT ${REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${REPORT_ASSETS_CPP} "-DINPUTS=${REPORT_JS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${REPORT_JS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the Vega-Lite libraries into the report"
  VERBATIM)

add_library(mountscreen_report report.cpp report_page.cpp ${REPORT_ASSETS_CPP})
target_include_directories(mountscreen_report PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mountscreen_report
  PUBLIC mountscreen_screen
  PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)
