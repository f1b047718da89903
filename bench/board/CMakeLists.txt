# doa-board-budgets: per-call costs of the real-time pieces (DOA inference, one filter update,
# the M10P parser) counted as instructions inside the emulated Cortex-A72 (qemu -icount
# shift=0); tests/board/run-budgets boots it. A plain tool printing a table, not a Google
# Benchmark: it must run in the guest without the benchmark library's timing loop.
doa_library(NAME doa_board_budgets
  SOURCES call_stats.cc instruction_clock.cc inference_budget.cc parser_budget.cc
          filter_budget.cc replay_input.cc
  DEPS doa::sim doa::slam doa::slam_toml
  PUBLIC_DEPS doa::nn doa::m10p doa::common)
doa_executable(NAME doa-board-budgets SOURCES budgets_main.cc DEPS doa_board_budgets doa::command_line)

# The tool's clock-independent parts (summary statistics, replay loader, parser samples,
# inference rows): ctest -R board_ runs it with tests/board's harness test.
doa_test(NAME board_budgets_test SOURCES budget_helpers_test.cc DEPS doa_board_budgets doa::m10p)
