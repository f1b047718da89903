doa_test(NAME sim_test
  SOURCES world_test.cc ray_caster_test.cc route_test.cc degeneracy_label_test.cc
          lidar_model_test.cc scenario_test.cc simulator_test.cc
  DEPS doa::sim)
# Replay folders against the other modules' readers (drivers, CARMEN reader).
doa_test(NAME sim_replay_test SOURCES replay_test.cc DEPS doa::sim doa::slam doa::carmen)
# doa-eval's ate and detection metrics (tools/eval/ate*, detection*).
doa_test(NAME sim_eval_test SOURCES eval_metrics_test.cc DEPS doa::eval_sim)
# libFuzzer (fuzz preset): world, scenario, labels.csv and factor.csv parsers.
doa_fuzzer(NAME sim_text_parsers_fuzz SOURCES text_parsers_fuzz.cc DEPS doa::sim doa::eval_sim)
# doa-agent-eval's summary over seeds (tools/agent-eval/seed_summary.h).
doa_test(NAME agent_eval_summary_test SOURCES seed_summary_test.cc DEPS doa::agent_eval_summary)
