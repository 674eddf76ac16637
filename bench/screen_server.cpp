// `screen RULES DATA --format json` as a call in a process that stays up: the in-process
// side of bench/screen_vs_duckdb.mjs, timed the way DuckDB's side is (DuckDB's instance
// is created once, before timing, and each query runs in it).
//
// Each line on stdin runs one screen through screen::run, as the CLI's plain `screen`
// does: open the dataset (the Parquet footer is read and parsed again every time),
// load and bind the rule file, scan, derive the thresholds and render the JSON report. One line
// comes back per run:
//   {"wall_ms": W, "cpu_ms": C, "report": {...the CLI's JSON report...}}
// W is steady-clock wall time of the run, C the process's user + system CPU time over
// it (all threads). Not timed: process start and exit; the executor lives for the process.
//   screen_server RULES.req DATA.parquet
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "engine/report/screen_text.hpp"
#include "engine/screen/request.hpp"

namespace {

double cpu_ms() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const auto ms = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) / 1e3;
  };
  return ms(ru.ru_utime) + ms(ru.ru_stime);
}

std::string screen_once(const std::string& rules, const std::string& data_path,
                        mountscreen::exec::Executor& executor) {
  using namespace mountscreen;
  const io::Dataset data = io::Dataset::open(data_path, &executor);
  screen::Request request;
  request.rules.push_back({rules, std::nullopt, {}});
  request.executor = &executor;  // keep_rows false: as the CLI without --report or --explain
  return report::render_json(screen::run(request, data).run.report);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fputs("usage: screen_server RULES.req DATA.parquet (one run per line on stdin)\n", stderr);
    return 2;
  }
  mountscreen::exec::Executor executor;
  std::string line;
  while (std::getline(std::cin, line)) {
    try {
      const double c0 = cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      std::string report = screen_once(argv[1], argv[2], executor);
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = cpu_ms();
      // One line per run: a JSON string holds no raw newline, so they are spacing only.
      for (char& ch : report) ch = ch == '\n' ? ' ' : ch;
      std::printf("{\"wall_ms\": %.4f, \"cpu_ms\": %.4f, \"report\": %s}\n",
                  std::chrono::duration<double, std::milli>(t1 - t0).count(), c1 - c0,
                  report.c_str());
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "screen_server: %s\n", e.what());
      return 1;
    }
  }
  return 0;
}
