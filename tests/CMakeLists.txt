find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(moretree_tests
  test_paths.cpp
  engine/episode_test.cpp
  engine/push_sampler_test.cpp
  engine/recording_test.cpp
  engine/search_test.cpp
  engine/tree_test.cpp
  engine/transition_cache_test.cpp
  experiments/cli_test.cpp
  experiments/config_test.cpp
  experiments/eval_setup_test.cpp
  experiments/study_test.cpp
  experiments/png_io_test.cpp
  kernels/image_ops_test.cpp
  nets/batching_server_test.cpp
  robot/robotiq_protocol_test.cpp
  robot/rtde_protocol_test.cpp
  robot/emulator_test.cpp
  robot/perception_test.cpp
  robot/calibration_test.cpp
  robot/realsense_test.cpp
  nets/cross_version_test.cpp
  nets/cuda_graph_test.cpp
  nets/grasp_oracle_test.cpp
  nets/network_test.cpp
  nets/fold_test.cpp
  nets/push_data_test.cpp
  nets/rotation_test.cpp
  nets/torch_evaluator_test.cpp
  nets/window_test.cpp
  nets/train_test.cpp
  sim/case_generator_test.cpp
  sim/grasp_check_test.cpp
  sim/renderer_test.cpp
  sim/scene_test.cpp
  sim/shapes_test.cpp
  sim/sim_pool_test.cpp
  sim/state_test.cpp
  sim/workspace_test.cpp
  sim/world_test.cpp)
target_link_libraries(moretree_tests PRIVATE more_experiments GTest::gtest GTest::gtest_main SQLite::SQLite3 ${TORCH_LIBRARIES})
target_include_directories(moretree_tests PRIVATE ${PROJECT_SOURCE_DIR})
# The published cases are external data beside the checkout (never committed).
set(MORE_SHARED_CASES "${PROJECT_SOURCE_DIR}/../shared/cases" CACHE PATH "published benchmark cases")
target_compile_definitions(moretree_tests PRIVATE
  MORE_SHARED_CASES="${MORE_SHARED_CASES}"
  MORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MORE_BINARY="$<TARGET_FILE:moretree>")
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(moretree_tests PRIVATE MORE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(moretree_tests moretree)  # the kill-and-resume test runs the program
# The allocator settings `moretree train` gives itself (experiments/main.cpp): the training
# tests' big tensors stay mapped between steps instead of faulting in again at each one.
gtest_discover_tests(moretree_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT
  "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=1073741824:glibc.malloc.trim_threshold=4294967295")

# The program itself, end to end.
set(MT $<TARGET_FILE:moretree>)
set(RUNS ${CMAKE_BINARY_DIR}/test_runs)
add_test(NAME cli.help COMMAND ${MT} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "subcommands:.*sim.*cases")
add_test(NAME cli.sim_render_help COMMAND ${MT} sim render --help)
set_tests_properties(cli.sim_render_help PROPERTIES PASS_REGULAR_EXPRESSION "--case.*--out.*--set")
# Every subcommand answers --help with its flags (tables and export did not, before session 35).
set(MORE_SUBCOMMANDS "demo" "solve" "collect grasps" "collect mcts" "train gpn" "train ppn" "eval" "eval gpn"
    "eval ppn" "sweep" "tables" "export notebook" "export figures" "export curve" "nets info" "nets init"
    "nets predict" "bench search" "bench nets" "bench all" "bench kernels" "robot emulate" "robot check"
    "robot run" "sim render" "sim push" "sim bench" "cases generate" "cases check" "config show" "config keys"
    "info")
list(JOIN MORE_SUBCOMMANDS "|" MORE_SUBCOMMANDS_TEXT)
add_test(NAME cli.every_subcommand_help COMMAND bash -c
  "IFS='|'; for s in $1; do IFS=' '; \"$0\" $s --help > /dev/null 2>&1 || { echo \"no help: $s\"; exit 1; }; IFS='|'; done; echo all answer"
  ${MT} "${MORE_SUBCOMMANDS_TEXT}")
set_tests_properties(cli.every_subcommand_help PROPERTIES PASS_REGULAR_EXPRESSION "all answer")
# A flag's value that does not parse is an error that names the flag.
add_test(NAME cli.bad_flag_value COMMAND ${MT} solve --case ${PROJECT_SOURCE_DIR}/data/cases/case000.txt --seed abc --out ${RUNS}/bad_value)
set_tests_properties(cli.bad_flag_value PROPERTIES PASS_REGULAR_EXPRESSION "error: --seed: cannot read 'abc' as its value")
add_test(NAME cli.bad_list_item COMMAND ${MT} bench search --threads 1,b --cases ${PROJECT_SOURCE_DIR}/data/cases)
set_tests_properties(cli.bad_list_item PROPERTIES PASS_REGULAR_EXPRESSION "error: --threads: 'b' is not a number")
add_test(NAME cli.unknown_key COMMAND ${MT} config show --set sim.no_such_key=1)
set_tests_properties(cli.unknown_key PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.unknown_key_message COMMAND ${MT} config show --set sim.no_such_key=1)
set_tests_properties(cli.unknown_key_message PROPERTIES PASS_REGULAR_EXPRESSION "unknown key 'sim.no_such_key'")
add_test(NAME cli.demo COMMAND ${MT} demo --out ${RUNS}/demo)
# The main job runs the shipped GPN and PPN (data/models/gpn_l3.pt and ppn_v6.pt,
# experiments::kShippedGpn and kShippedPpn) by default.
set_tests_properties(cli.demo PROPERTIES PASS_REGULAR_EXPRESSION "gpn resnet18 w0.250 \\+ ppn resnet34 w0.250 cpu.*demo generated-seed1: more-50, 1 thread.*: retrieved after")
add_test(NAME cli.demo_no_shipped_gpn COMMAND ${MT} demo --out ${RUNS}/demo_no_gpn)
set_tests_properties(cli.demo_no_shipped_gpn PROPERTIES ENVIRONMENT "MORETREE_MODELS=${RUNS}/no_models"
                     PASS_REGULAR_EXPRESSION "shipped checkpoint .*no_models/gpn_l3.pt: no such file \\(set MORETREE_MODELS")
add_test(NAME cli.demo_no_shipped_ppn COMMAND ${MT} demo --gpn oracle --out ${RUNS}/demo_no_ppn)
set_tests_properties(cli.demo_no_shipped_ppn PROPERTIES ENVIRONMENT "MORETREE_MODELS=${RUNS}/no_models"
                     PASS_REGULAR_EXPRESSION "shipped checkpoint .*no_models/ppn_v6.pt: no such file \\(set MORETREE_MODELS to the folder holding it, or give --ppn constant")
# eval gpn: the shipped GPN's best grasps against the physics, and how many states its gate
# leaves a successful grasp (--gate-cap).
# Fresh scene 0 of seed 1000 after one push has a feasible grasp; its 4 successful grasps pass
# the published gate, and none the heightmap check with 13 rows and 35 free.
add_test(NAME cli.eval_gpn COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --seed 1000
         --scenes 1 --pushes 1 --gate-cap --out ${RUNS}/eval_gpn.json)
set_tests_properties(cli.eval_gpn PROPERTIES PASS_REGULAR_EXPRESSION
                     "eval gpn: 2 states, 1 with a feasible grasp.*the gate admits a successful grasp in 1 of the 1")
add_test(NAME cli.eval_gpn_strict COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --seed 1000
         --scenes 1 --pushes 1 --gate-cap --set nets.finger_check=heightmap --set nets.finger_rows=13
         --set nets.finger_free_px=35 --out ${RUNS}/eval_gpn_strict.json)
set_tests_properties(cli.eval_gpn_strict PROPERTIES PASS_REGULAR_EXPRESSION
                     "the gate admits a successful grasp in 0 of the 1")
# --pictures: round 1's best grasp of scene 1 after 3 pushes (seed 1000) closes on nothing under
# the fingers' gate with the pads of the sessions before 23 (no rolling friction; with it, that
# grasp holds); its picture is written under that name.
add_test(NAME cli.eval_gpn_pictures COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt
         --seed 1000 --scenes 2 --pushes 3 --set nets.window=0 --set nets.finger_check=heightmap
         --set nets.finger_rows=11 --set nets.finger_free_px=35 --set nets.window_halve=1 --set nets.window_zero=1
         --set sim.finger_rolling_friction=0 --pictures ${RUNS}/gpn_pictures --out ${RUNS}/eval_gpn_pictures.json)
set_tests_properties(cli.eval_gpn_pictures PROPERTIES PASS_REGULAR_EXPRESSION "8 states, 3 with a feasible grasp.*held the target in 2")
add_test(NAME cli.eval_gpn_pictures_files COMMAND ${CMAKE_COMMAND} -E sha256sum ${RUNS}/gpn_pictures/scene1_push3_empty.png)
set_tests_properties(cli.eval_gpn_pictures_files PROPERTIES DEPENDS cli.eval_gpn_pictures PASS_REGULAR_EXPRESSION "scene1_push3_empty.png")
# --pick: each push the best of 3 by the model's max R; the states where max R > R_g* are counted.
add_test(NAME cli.eval_gpn_pick COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --seed 1000
         --scenes 1 --pushes 2 --pick 3 --out ${RUNS}/eval_gpn_pick.json)
set_tests_properties(cli.eval_gpn_pick PROPERTIES PASS_REGULAR_EXPRESSION
                     "eval gpn: 3 states.*of the [0-3] feasible states with max R > 0.80 \\(where a planner grasps\\), the best grasp held in [0-3] .*pushes picked as the best of 3 by max R")
# Benchmark-like scenes (the target not graspable before a push), each state's target lean counted.
add_test(NAME cli.eval_gpn_adversarial COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --seed 1000
         --scenes 2 --pushes 1 --adversarial --out ${RUNS}/eval_gpn_adversarial.json)
set_tests_properties(cli.eval_gpn_adversarial PROPERTIES PASS_REGULAR_EXPRESSION
                     "eval gpn: 4 states.*in [0-4] of the 4 states the target leans more than 10 degrees from its nearest face")
add_test(NAME cli.eval_gpn_adversarial_json COMMAND /usr/bin/python3 -c
         "import json; r = json.load(open('${RUNS}/eval_gpn_adversarial.json')); assert r['adversarial'] is True and r['states_leaning'] >= 0; assert all('target_lean_deg' in f for f in r['feasible']); print('lean ok', r['states_leaning'])")
set_tests_properties(cli.eval_gpn_adversarial_json PROPERTIES DEPENDS cli.eval_gpn_adversarial PASS_REGULAR_EXPRESSION "lean ok")
# eval gpn --leaning: every state's target leans on a neighbour.
add_test(NAME cli.eval_gpn_leaning COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --seed 1000
         --scenes 2 --pushes 1 --leaning 300 --out ${RUNS}/eval_gpn_leaning.json)
set_tests_properties(cli.eval_gpn_leaning PROPERTIES PASS_REGULAR_EXPRESSION
                     "of all [0-9]+ states with max R > 0.80, the best grasp held in [0-9]+.*each state found with up to 300 random pushes")
add_test(NAME cli.eval_gpn_leaning_json COMMAND /usr/bin/python3 -c
         "import json; r = json.load(open('${RUNS}/eval_gpn_leaning.json')); assert r['states'] >= 1 and r['states_leaning'] == r['states'], r; assert all(f['target_lean_deg'] > 10 for f in r['feasible']); assert r['leaning_pushes'] >= r['states']; print('leaning ok', r['states'])")
set_tests_properties(cli.eval_gpn_leaning_json PROPERTIES DEPENDS cli.eval_gpn_leaning PASS_REGULAR_EXPRESSION "leaning ok")
# --regrasp: every state after the first is the scene a random failed grasp left (the states an
# episode retries in since session 41), counted apart.
add_test(NAME cli.eval_gpn_regrasp COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_l3.pt --seed 4
         --scenes 2 --pushes 2 --regrasp 16 --config ${PROJECT_SOURCE_DIR}/configs/fingers_soft.json --out ${RUNS}/eval_gpn_regrasp.json)
set_tests_properties(cli.eval_gpn_regrasp PROPERTIES PASS_REGULAR_EXPRESSION
                     "eval gpn: [1-9][0-9]* states left by a failed grasp \\([1-9][0-9]* grasps run to find them\\), [1-9][0-9]* of them feasible")
add_test(NAME cli.eval_gpn_regrasp_json COMMAND /usr/bin/python3 -c
         "import json; r = json.load(open('${RUNS}/eval_gpn_regrasp.json')); f = [s for s in r['feasible'] if s['after_failed_grasp']]; assert len(f) == r['feasible_after_failed_grasp'] >= 1, r; assert all(s['pushes'] > 0 for s in f), f; assert r['after_failed_grasp_held'] == sum(s['outcome'] == 'success' for s in f), r; assert r['states_after_failed_grasp'] <= r['states'] - 2, r; print('regrasp ok', len(f))")
set_tests_properties(cli.eval_gpn_regrasp_json PROPERTIES DEPENDS cli.eval_gpn_regrasp PASS_REGULAR_EXPRESSION "regrasp ok")
add_test(NAME cli.eval_gpn_regrasp_bad COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_l3.pt --regrasp 4 --pick 2)
set_tests_properties(cli.eval_gpn_regrasp_bad PROPERTIES PASS_REGULAR_EXPRESSION "--regrasp: not with --pick or --leaning")
add_test(NAME cli.eval_gpn_pick_bad COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --pick 0)
set_tests_properties(cli.eval_gpn_pick_bad PROPERTIES PASS_REGULAR_EXPRESSION "--pick: expected 1..100")
# --pair-angles min: the same states (random pushes), each best grasp's value at most the
# published maximum's, and only grasps the two orientations both admit.
add_test(NAME cli.eval_gpn_pair_plain COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --seed 1000
         --scenes 2 --pushes 3 --out ${RUNS}/eval_gpn_pair_off.json)
set_tests_properties(cli.eval_gpn_pair_plain PROPERTIES FIXTURES_SETUP gpn_pair_off PASS_REGULAR_EXPRESSION "eval gpn: 8 states")
add_test(NAME cli.eval_gpn_pair_min COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --seed 1000
         --scenes 2 --pushes 3 --pair-angles min --out ${RUNS}/eval_gpn_pair_min.json)
set_tests_properties(cli.eval_gpn_pair_min PROPERTIES FIXTURES_SETUP gpn_pair_min PASS_REGULAR_EXPRESSION "eval gpn: 8 states")
add_test(NAME cli.eval_gpn_pair_values COMMAND /usr/bin/python3 -c
         "import json; a = json.load(open('${RUNS}/eval_gpn_pair_off.json')); b = json.load(open('${RUNS}/eval_gpn_pair_min.json')); assert b['pair_angles'] == 'min' and a['pair_angles'] == 'off'; assert a['states'] == b['states'] and len(a['feasible']) == len(b['feasible']); pairs = list(zip(a['feasible'], b['feasible'])); assert all((x['scene'], x['pushes']) == (y['scene'], y['pushes']) and y['max_r'] <= x['max_r'] + 1e-6 for x, y in pairs), pairs; print('paired', len(pairs), 'states, lower or equal')")
set_tests_properties(cli.eval_gpn_pair_values PROPERTIES FIXTURES_REQUIRED "gpn_pair_off;gpn_pair_min"
                     PASS_REGULAR_EXPRESSION "paired [0-9]+ states, lower or equal")
add_test(NAME cli.eval_gpn_pair_bad COMMAND ${MT} eval gpn --model ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt --pair-angles max)
set_tests_properties(cli.eval_gpn_pair_bad PROPERTIES PASS_REGULAR_EXPRESSION "--pair-angles: expected off, min or mean, got 'max'")
add_test(NAME cli.eval_gpn_no_model COMMAND ${MT} eval gpn --scenes 1)
set_tests_properties(cli.eval_gpn_no_model PROPERTIES PASS_REGULAR_EXPRESSION "--model is required")
add_test(NAME cli.sim_render COMMAND ${MT} sim render --case ${PROJECT_SOURCE_DIR}/data/cases/case000.txt --out ${RUNS}/render)
add_test(NAME cli.sim_render_files COMMAND ${CMAKE_COMMAND} -E cat ${RUNS}/render/scene.json ${RUNS}/render/config.json)
set_tests_properties(cli.sim_render_files PROPERTIES DEPENDS cli.sim_render PASS_REGULAR_EXPRESSION "\"objects\".*\"time_step\"")
add_test(NAME cli.sim_push COMMAND ${MT} sim push --case ${PROJECT_SOURCE_DIR}/data/cases/case000.txt --push 0.30,0.0,0.40,0.0 --out ${RUNS}/push)
add_test(NAME cli.sim_bench COMMAND ${MT} sim bench --cases ${PROJECT_SOURCE_DIR}/data/cases --threads 1,2 --pushes 3 --renders 10 --out ${RUNS}/bench.json)
set_tests_properties(cli.sim_bench PROPERTIES PASS_REGULAR_EXPRESSION "pushes/s.*pushes that left an object leaning more than 10 degrees from its nearest face: [0-9]+ of [1-9][0-9]* \\(the target: [0-9]+\\)")
add_test(NAME cli.cases_generate COMMAND ${MT} cases generate --count 2 --seed 5 --objects 5-7 --out ${RUNS}/cases)
add_test(NAME cli.bad_case COMMAND ${MT} sim render --case ${PROJECT_SOURCE_DIR}/tests/sim/data/bad_shape.txt --out ${RUNS}/bad)
set_tests_properties(cli.bad_case PROPERTIES PASS_REGULAR_EXPRESSION "bad_shape.txt:2: field shape: unknown shape 'sphere.urdf'")

add_test(NAME cli.solve COMMAND ${MT} solve --case ${PROJECT_SOURCE_DIR}/data/cases/case001.txt --method more --budget 20 --threads 2 --out ${RUNS}/solve)
set_tests_properties(cli.solve PROPERTIES PASS_REGULAR_EXPRESSION "solve case001: more-20, 2 thread.*retrieved")
add_test(NAME cli.solve_files COMMAND ${CMAKE_COMMAND} -E cat ${RUNS}/solve/episode.json ${RUNS}/solve/step1_tree.dot)
set_tests_properties(cli.solve_files PROPERTIES DEPENDS cli.solve PASS_REGULAR_EXPRESSION "\"steps\".*digraph tree")
add_test(NAME cli.solve_bad_method COMMAND ${MT} solve --method greedy --out ${RUNS}/bad_solve)
set_tests_properties(cli.solve_bad_method PROPERTIES PASS_REGULAR_EXPRESSION "expected mcts, more or ppn, got 'greedy'")
add_test(NAME cli.bench_search COMMAND ${MT} bench search --cases ${PROJECT_SOURCE_DIR}/data/cases --limit 2 --budget 5 --threads 1,2 --server on --out ${RUNS}/bench_search.json)
set_tests_properties(cli.bench_search PROPERTIES PASS_REGULAR_EXPRESSION "iter/s.*more +5 +2")
add_test(NAME cli.bench_nets_devices COMMAND ${MT} bench nets --width 0.25 --batch 1 --iterations 1 --devices cpu,cpu --out ${RUNS}/bench_nets_devices.json)
set_tests_properties(cli.bench_nets_devices PROPERTIES PASS_REGULAR_EXPRESSION "devices +GPN states/s +per device[^0-9]+fp32 +1 +2 +[0-9.]+")
add_test(NAME cli.bench_all COMMAND ${MT} bench all --quick --cases ${PROJECT_SOURCE_DIR}/data/cases --out ${RUNS}/bench_all)
set_tests_properties(cli.bench_all PROPERTIES PASS_REGULAR_EXPRESSION "bench all: .*all.json and .*summary.md"
                     FAIL_REGULAR_EXPRESSION "failed")
# A part that fails (here the sim and the search, given no cases) costs only its own file: the
# others run, and the failure is named on stderr, in summary.md and in all.json.
add_test(NAME cli.bench_all_part_fails COMMAND ${MT} bench all --quick --cases ${RUNS}/no_such_cases --out ${RUNS}/bench_all_fail)
set_tests_properties(cli.bench_all_part_fails PROPERTIES
                     PASS_REGULAR_EXPRESSION "bench all: sim failed \\(exit status 1\\); going on.*bench all: failed: search, sim \\(the other parts are in")
add_test(NAME cli.bench_all_part_fails_files COMMAND ${CMAKE_COMMAND} -E cat ${RUNS}/bench_all_fail/summary.md ${RUNS}/bench_all_fail/all.json)
set_tests_properties(cli.bench_all_part_fails_files PROPERTIES DEPENDS cli.bench_all_part_fails
                     PASS_REGULAR_EXPRESSION "## Simulator[^#]*Failed\\*\\*: exit status 1 \\(its output: sim.log\\)[^#]*not a folder of case files[^#]*## Networks[^#]*\\| fp32 \\| 4 \\|.*\"search\": {[^}]*\"failed\": \"exit status 1\",[^}]*\"last_lines\": [^}]*not a folder of case files")
add_test(NAME cli.bench_all_files COMMAND ${CMAKE_COMMAND} -E cat ${RUNS}/bench_all/summary.md ${RUNS}/bench_all/all.json)
set_tests_properties(cli.bench_all_files PROPERTIES DEPENDS cli.bench_all
                     PASS_REGULAR_EXPRESSION "## Simulator.*## Networks.*## Search.*## Image kernels.*\\| grasp_reduce \\| 4 \\|.*\"build\".*\"host\".*\"kernels\": {.*\"rows\"")
add_test(NAME cli.bench_kernels COMMAND ${MT} bench kernels --batch 1,2 --iterations 1 --states 2 --out ${RUNS}/bench_kernels.json)
set_tests_properties(cli.bench_kernels PROPERTIES
                     PASS_REGULAR_EXPRESSION "rotate_pad\\+unrotate_crop +1 .*grasp_reduce +2 .*rasterize +2 .*results in")
add_test(NAME cli.bench_kernels_bad_device COMMAND ${MT} bench kernels --device cuda --batch 1)
set_tests_properties(cli.bench_kernels_bad_device PROPERTIES PASS_REGULAR_EXPRESSION "--device cuda: no CUDA device")
# A study, its tables, figures and notebook; the notebook is validated and executed.
add_test(NAME cli.study_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/study)
set_tests_properties(cli.study_clean PROPERTIES FIXTURES_SETUP study_fresh)
add_test(NAME cli.study_eval COMMAND ${MT} eval --cases ${PROJECT_SOURCE_DIR}/data/cases --limit 2 --methods mcts,ppn
         --budgets 5,10 --trials 2 --db ${RUNS}/study/study.db)
set_tests_properties(cli.study_eval PROPERTIES FIXTURES_REQUIRED study_fresh FIXTURES_SETUP study
                     PASS_REGULAR_EXPRESSION "\\| mcts \\| 5 \\|.*\\| ppn \\| - \\|.*12 episodes in the grid \\(0 were already there\\)")
add_test(NAME cli.study_eval_again COMMAND ${MT} eval --cases ${PROJECT_SOURCE_DIR}/data/cases --limit 2 --methods mcts,ppn
         --budgets 5,10 --trials 2 --db ${RUNS}/study/study.db)
set_tests_properties(cli.study_eval_again PROPERTIES FIXTURES_REQUIRED study DEPENDS cli.study_eval
                     PASS_REGULAR_EXPRESSION "12 episodes in the grid \\(12 were already there\\)")
add_test(NAME cli.study_tables_latex COMMAND ${MT} tables --db ${RUNS}/study/study.db --format latex --group method,budget,case)
set_tests_properties(cli.study_tables_latex PROPERTIES FIXTURES_REQUIRED study PASS_REGULAR_EXPRESSION "begin\\{tabular\\}.*cases/case000.txt")
add_test(NAME cli.study_tables_failures COMMAND ${MT} tables --db ${RUNS}/study/study.db --failures)
set_tests_properties(cli.study_tables_failures PROPERTIES FIXTURES_REQUIRED study PASS_REGULAR_EXPRESSION
                     "failed grasps: collision.*wrong object.*\\| cases \\| mcts \\| 5 \\| - \\| 4 \\| [0-4] \\|.*\\| cases \\| ppn \\| - \\| - \\| 4 \\|")
add_test(NAME cli.study_tables_missing COMMAND ${MT} tables --db ${RUNS}/study/none.db)
set_tests_properties(cli.study_tables_missing PROPERTIES PASS_REGULAR_EXPRESSION "none.db: no such file")
add_test(NAME cli.study_figures COMMAND ${MT} export figures --db ${RUNS}/study/study.db --out ${RUNS}/study/figures)
set_tests_properties(cli.study_figures PROPERTIES FIXTURES_REQUIRED study
                     PASS_REGULAR_EXPRESSION "fig6_actions_per_case.png.*fig8_actions_vs_budget.png.*throughput_batch_vs_threads.png")
add_test(NAME cli.study_notebook COMMAND ${MT} export notebook --db ${RUNS}/study/study.db --out ${RUNS}/study/report.ipynb)
set_tests_properties(cli.study_notebook PROPERTIES FIXTURES_REQUIRED study FIXTURES_SETUP notebook
                     PASS_REGULAR_EXPRESSION "report.ipynb \\(5 figures")
find_program(MORE_JUPYTER jupyter PATHS /usr/bin NO_DEFAULT_PATH)
if(MORE_JUPYTER)
  add_test(NAME cli.study_notebook_valid COMMAND /usr/bin/python3 -c
           "import nbformat; nb = nbformat.read('${RUNS}/study/report.ipynb', as_version=4); nbformat.validate(nb); print('valid', len(nb.cells))")
  set_tests_properties(cli.study_notebook_valid PROPERTIES FIXTURES_REQUIRED notebook PASS_REGULAR_EXPRESSION "valid [0-9]+")
  add_test(NAME cli.study_notebook_executes COMMAND ${MORE_JUPYTER} nbconvert --to notebook --execute
           ${RUNS}/study/report.ipynb --output executed.ipynb)
  set_tests_properties(cli.study_notebook_executes PROPERTIES FIXTURES_REQUIRED notebook)
endif()
add_test(NAME cli.collect_clean COMMAND ${CMAKE_COMMAND} -E remove_directory ${RUNS}/collect ${RUNS}/collect_gpn)
add_test(NAME cli.collect_mcts COMMAND ${MT} collect mcts --scenes 2 --budget 20 --targets 2 --out ${RUNS}/collect)
set_tests_properties(cli.collect_mcts PROPERTIES DEPENDS cli.collect_clean PASS_REGULAR_EXPRESSION "2 scenes \\(0 already there\\)")
add_test(NAME cli.collect_mcts_resume COMMAND ${MT} collect mcts --scenes 3 --budget 20 --targets 2 --out ${RUNS}/collect)
set_tests_properties(cli.collect_mcts_resume PROPERTIES DEPENDS cli.collect_mcts PASS_REGULAR_EXPRESSION "3 scenes \\(2 already there\\)")
# With a network the workers share one evaluator behind the batching server (on the H200 one
# replica per worker took 276 s to warm up, and their CUDA graph captures aborted the run).
add_test(NAME cli.collect_mcts_gpn COMMAND ${MT} collect mcts --scenes 2 --workers 2 --budget 8 --targets 1
         --gpn ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --out ${RUNS}/collect_gpn)
set_tests_properties(cli.collect_mcts_gpn PROPERTIES DEPENDS cli.collect_clean PASS_REGULAR_EXPRESSION
                     "2 scenes \\(0 already there\\).* with 2 workers \\(one served evaluator shared\\)")
# The PPN trained on those shards (scene 0 held out), the curve written; a folder without push
# shards is an error naming it, and so is a bad per-stage list.
add_test(NAME cli.train_ppn COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_trained.pt --width 0.125
         --epochs 1 --stages 1 --holdout 3 --curve ${RUNS}/ppn_curve.csv)
set_tests_properties(cli.train_ppn PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "train ppn: stage 1 \\(batch 8, lr 0.0001\\): [0-9]+ training labels of [0-9]+ states in 2 scenes, [0-9]+ held-out labels")
# Roots only with an L2 penalty: fewer training labels than cli.train_ppn's, the same held-out
# ones; a resume without the flags it was started with is refused, naming the flag.
add_test(NAME cli.train_ppn_roots COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_roots.pt --width 0.125
         --epochs 1 --stages 1 --holdout 3 --max-depth 0 --weight-decay 1e-4)
set_tests_properties(cli.train_ppn_roots PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "train ppn: stage 1 \\(batch 8, lr 0.0001\\): [0-9]+ training labels of [0-9]+ states in 2 scenes, [0-9]+ held-out labels")
add_test(NAME cli.train_ppn_roots_resume COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_roots.pt
         --epochs 1 --stages 1 --holdout 3 --resume)
set_tests_properties(cli.train_ppn_roots_resume PROPERTIES DEPENDS cli.train_ppn_roots
                     PASS_REGULAR_EXPRESSION "it was started with --max-depth 0, not without it")
# The ranking term over each state's pushes (batches of whole states) trains through the CLI;
# a temperature of 0 is refused, naming the flag.
add_test(NAME cli.train_ppn_rank COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_rank.pt --width 0.125
         --epochs 1 --stages 1 --holdout 3 --rank-weight 0.5 --rank-temp 0.2)
set_tests_properties(cli.train_ppn_rank PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "train ppn: stage 1 \\(batch 8, lr 0.0001\\): [0-9]+ training labels of [0-9]+ states in 2 scenes, [0-9]+ held-out labels")
add_test(NAME cli.train_ppn_rank_bad COMMAND ${MT} train ppn --data ${RUNS}/nowhere --out ${RUNS}/x.pt --rank-temp 0)
set_tests_properties(cli.train_ppn_rank_bad PROPERTIES PASS_REGULAR_EXPRESSION "--rank-temp: expected above 0")
add_test(NAME cli.train_ppn_depth_bad COMMAND ${MT} train ppn --data ${RUNS}/nowhere --out ${RUNS}/x.pt --max-depth -3)
set_tests_properties(cli.train_ppn_depth_bad PROPERTIES PASS_REGULAR_EXPRESSION "--max-depth: expected -1 \\(all\\) or at least 0")
# Stopped after its first epoch, then resumed to the end of the schedule.
add_test(NAME cli.train_ppn_stop COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_resumed.pt --width 0.125
         --epochs 2,1 --holdout 3 --stop-after 0.00001 --curve ${RUNS}/ppn_resumed_curve.csv)
set_tests_properties(cli.train_ppn_stop PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "1 of 2 epochs done.*stopped in stage 1; `--resume` with the same flags goes on")
# A resume with another schedule is refused, naming the flag and the value it was started with.
add_test(NAME cli.train_ppn_resume_mismatch COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_resumed.pt
         --epochs 2,1 --holdout 3 --batch 16 --resume)
set_tests_properties(cli.train_ppn_resume_mismatch PROPERTIES DEPENDS cli.train_ppn_stop
                     PASS_REGULAR_EXPRESSION "ppn_resumed.pt.train.json: it was started with --batch \\[8,28\\], not \\[16,16\\]")
add_test(NAME cli.train_ppn_resume COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_resumed.pt
         --epochs 2,1 --holdout 3 --resume --curve ${RUNS}/ppn_resumed_curve.csv)
set_tests_properties(cli.train_ppn_resume PROPERTIES DEPENDS "cli.train_ppn_stop;cli.train_ppn_resume_mismatch"
                     PASS_REGULAR_EXPRESSION "resuming stage 1 after 1 epochs.*stage 1 .*2 of 2 epochs done.*stage 2 .*1 of 1 epochs done")
add_test(NAME cli.train_ppn_resume_done COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_resumed.pt
         --epochs 2,1 --holdout 3 --resume)
set_tests_properties(cli.train_ppn_resume_done PROPERTIES DEPENDS cli.train_ppn_resume
                     PASS_REGULAR_EXPRESSION "ppn_resumed.pt has finished its schedule; nothing to resume")
# The resumed curve holds all three epochs, its seconds counted on from the first run's.
add_test(NAME cli.train_ppn_resume_curve COMMAND awk -F, "NR > 1 { if ($8 < t) exit 1; t = $8; n++ } END { exit n != 3 }"
         ${RUNS}/ppn_resumed_curve.csv)
set_tests_properties(cli.train_ppn_resume_curve PROPERTIES DEPENDS cli.train_ppn_resume)
# --best keeps the epoch of the lowest held-out loss (here over two stages) as a checkpoint of
# its own, which loads as a PPN; it needs held-out scenes and another file than --out.
add_test(NAME cli.train_ppn_best COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/ppn_last.pt --width 0.125
         --epochs 2,1 --holdout 3 --best ${RUNS}/ppn_best.pt)
set_tests_properties(cli.train_ppn_best PROPERTIES DEPENDS cli.collect_mcts_resume PASS_REGULAR_EXPRESSION
                     "the lowest held-out loss so far, [0-9.]+, was after stage [12]'s epoch [12]: .*ppn_best.pt")
add_test(NAME cli.train_ppn_best_loads COMMAND ${MT} nets info --model ${RUNS}/ppn_best.pt)
set_tests_properties(cli.train_ppn_best_loads PROPERTIES DEPENDS cli.train_ppn_best PASS_REGULAR_EXPRESSION "ppn")
add_test(NAME cli.train_ppn_best_no_holdout COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/x.pt
         --holdout 0 --best ${RUNS}/y.pt)
set_tests_properties(cli.train_ppn_best_no_holdout PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "--best picks an epoch by its held-out loss: it needs --holdout N")
# A PPN's figures on those shards, every scene held out; a GPN checkpoint is refused by name.
add_test(NAME cli.eval_ppn COMMAND ${MT} eval ppn --model ${PROJECT_SOURCE_DIR}/tests/nets/data/host_ppn.pt
         --data ${RUNS}/collect --out ${RUNS}/eval_ppn.json)
set_tests_properties(cli.eval_ppn PROPERTIES DEPENDS cli.collect_mcts_resume PASS_REGULAR_EXPRESSION
                     "eval ppn: [1-9][0-9]* labels of [1-9][0-9]* states in 3 scenes; .* at [1-9][0-9]* tree roots")
# Two folders are two collections: their scene 0, 1 and 2 are six scenes (here the same
# folder twice, which the counts must not merge).
add_test(NAME cli.eval_ppn_two_folders COMMAND ${MT} eval ppn --model ${PROJECT_SOURCE_DIR}/tests/nets/data/host_ppn.pt
         --data ${RUNS}/collect,${RUNS}/collect)
set_tests_properties(cli.eval_ppn_two_folders PROPERTIES DEPENDS cli.collect_mcts_resume PASS_REGULAR_EXPRESSION
                     "eval ppn: [1-9][0-9]* labels of [1-9][0-9]* states in 6 scenes")
add_test(NAME cli.eval_ppn_not_ppn COMMAND ${MT} eval ppn --model ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --data ${RUNS}/collect)
set_tests_properties(cli.eval_ppn_not_ppn PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "--model: .*gpn.pt is not a PPN")
# Its curve as figures; a CSV that is not one names the line and field.
add_test(NAME cli.export_curve COMMAND ${MT} export curve --csv ${RUNS}/ppn_curve.csv --out ${RUNS}/curve_figures)
set_tests_properties(cli.export_curve PROPERTIES DEPENDS cli.train_ppn
                     PASS_REGULAR_EXPRESSION "ppn_curve_loss.png.*ppn_curve_validation.png.*export curve: 1 epochs from")
add_test(NAME cli.export_curve_bad COMMAND ${MT} export curve --csv ${PROJECT_SOURCE_DIR}/tests/experiments/data/bad_curve.csv
         --out ${RUNS}/curve_figures)
set_tests_properties(cli.export_curve_bad PROPERTIES PASS_REGULAR_EXPRESSION "bad_curve.csv:3: val_loss 'nan\\?' is not a number")
add_test(NAME cli.train_ppn_no_shards COMMAND ${MT} train ppn --data ${CMAKE_SOURCE_DIR}/configs --out ${RUNS}/x.pt)
set_tests_properties(cli.train_ppn_no_shards PROPERTIES PASS_REGULAR_EXPRESSION "no scene_\\*.shard files in .*configs")
add_test(NAME cli.train_ppn_bad_list COMMAND ${MT} train ppn --data ${RUNS}/collect --out ${RUNS}/x.pt --epochs 5,2,1)
set_tests_properties(cli.train_ppn_bad_list PROPERTIES DEPENDS cli.collect_mcts_resume
                     PASS_REGULAR_EXPRESSION "--epochs: expected 1 or 2 values, got 5,2,1")

add_test(NAME cli.nets_info COMMAND ${MT} nets info)
set_tests_properties(cli.nets_info PROPERTIES PASS_REGULAR_EXPRESSION "body 11176512.*body 21284672")
add_test(NAME cli.nets_init COMMAND ${MT} nets init --kind ppn --width 0.125 --out ${RUNS}/ppn_init.pt)
add_test(NAME cli.nets_info_model COMMAND ${MT} nets info --model ${RUNS}/ppn_init.pt)
set_tests_properties(cli.nets_info_model PROPERTIES DEPENDS cli.nets_init PASS_REGULAR_EXPRESSION "ppn ResNet-34 FPN, width 0.125.*untrained")
add_test(NAME cli.nets_predict COMMAND ${MT} nets predict --model ${PROJECT_SOURCE_DIR}/data/models/gpn.pt
         --ppn ${RUNS}/ppn_init.pt --out ${RUNS}/predict)
set_tests_properties(cli.nets_predict PROPERTIES DEPENDS cli.nets_init
                     PASS_REGULAR_EXPRESSION "GPN: max R [0-9.]+ at pixel.*PPN: [0-9]+ pushes.*prediction.json, grasp.png, push.png")
add_test(NAME cli.nets_average COMMAND ${MT} nets average --models ${PROJECT_SOURCE_DIR}/data/models/gpn_r1.pt,${PROJECT_SOURCE_DIR}/data/models/gpn_l3.pt
         --out ${RUNS}/gpn_mean.pt)
set_tests_properties(cli.nets_average PROPERTIES PASS_REGULAR_EXPRESSION "gpn_mean.pt +gpn ResNet-18 FPN, width 0.250.*the mean of 2 networks")
add_test(NAME cli.nets_info_average COMMAND ${MT} nets info --model ${RUNS}/gpn_mean.pt)
set_tests_properties(cli.nets_info_average PROPERTIES DEPENDS cli.nets_average PASS_REGULAR_EXPRESSION "command: moretree nets average --models")
add_test(NAME cli.nets_average_mismatch COMMAND ${MT} nets average --models ${PROJECT_SOURCE_DIR}/data/models/gpn_l3.pt,${RUNS}/ppn_init.pt
         --out ${RUNS}/gpn_ppn_mean.pt)
set_tests_properties(cli.nets_average_mismatch PROPERTIES DEPENDS cli.nets_init PASS_REGULAR_EXPRESSION "ppn_init.pt: a ppn ResNet-34 .*only networks of one spec can be averaged")
add_test(NAME cli.nets_info_bad COMMAND ${MT} nets info --model ${PROJECT_SOURCE_DIR}/data/cases/case000.txt)
set_tests_properties(cli.nets_info_bad PROPERTIES PASS_REGULAR_EXPRESSION "case000.txt: not a readable checkpoint")
add_test(NAME cli.collect_grasps COMMAND ${MT} collect grasps --scenes 2 --pushes 1 --out ${RUNS}/collect_grasps)
set_tests_properties(cli.collect_grasps PROPERTIES PASS_REGULAR_EXPRESSION "collect grasps: 2 scenes .* new attempts")
# On-policy attempts: the shipped GPN's own best grasps, run with physics (into a fresh folder:
# a rerun would resume and run nothing).
add_test(NAME cli.collect_grasps_top_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/collect_grasps_top)
set_tests_properties(cli.collect_grasps_top_clean PROPERTIES FIXTURES_SETUP grasps_top_fresh)
add_test(NAME cli.collect_grasps_top COMMAND ${MT} collect grasps --scenes 1 --pushes 3 --physics 2 --around 0 --top 3 --seed 3
         --gpn ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --out ${RUNS}/collect_grasps_top)
set_tests_properties(cli.collect_grasps_top PROPERTIES FIXTURES_REQUIRED grasps_top_fresh PASS_REGULAR_EXPRESSION "the network.s 3 best per state: [0-9]+ of [1-9][0-9]* held")
# Robust labels (--robust 1): the same collection (same seed) with every grasp that held run
# again 1 px either way along its closing axis. The attempts are the same, every success of
# the plain run was checked, and the successes are the plain run's less those relabelled.
add_test(NAME cli.collect_grasps_robust_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/grasps_plain ${RUNS}/grasps_robust)
set_tests_properties(cli.collect_grasps_robust_clean PROPERTIES FIXTURES_SETUP grasps_robust_fresh)
add_test(NAME cli.collect_grasps_plain COMMAND ${MT} collect grasps --scenes 2 --pushes 1 --physics 24 --around 0 --seed 3
         --out ${RUNS}/grasps_plain)
set_tests_properties(cli.collect_grasps_plain PROPERTIES FIXTURES_REQUIRED grasps_robust_fresh FIXTURES_SETUP grasps_plain
                     PASS_REGULAR_EXPRESSION "\\([1-9][0-9]* successful")
add_test(NAME cli.collect_grasps_robust COMMAND ${MT} collect grasps --scenes 2 --pushes 1 --physics 24 --around 0 --seed 3
         --robust 1 --out ${RUNS}/grasps_robust)
set_tests_properties(cli.collect_grasps_robust PROPERTIES FIXTURES_REQUIRED grasps_robust_fresh FIXTURES_SETUP grasps_robust
                     PASS_REGULAR_EXPRESSION "robust labels \\(1 px either way along the closing axis\\): [0-9]+ of [1-9][0-9]* grasps")
add_test(NAME cli.collect_grasps_robust_counts COMMAND /usr/bin/python3 -c
         "import json; a = json.load(open('${RUNS}/grasps_plain/manifest.json')); b = json.load(open('${RUNS}/grasps_robust/manifest.json')); assert a['new_attempts'] == b['new_attempts'], (a, b); assert b['robust_checked'] == a['new_successes'], (a, b); assert b['new_successes'] == a['new_successes'] - b['robust_relabelled'], (a, b); assert b['robust_physics'] >= b['robust_checked'], b; print('robust', b['robust_relabelled'], 'of', b['robust_checked'])")
set_tests_properties(cli.collect_grasps_robust_counts PROPERTIES FIXTURES_REQUIRED "grasps_plain;grasps_robust"
                     PASS_REGULAR_EXPRESSION "robust [0-9]+ of [1-9]")
add_test(NAME cli.collect_grasps_robust_bad COMMAND ${MT} collect grasps --scenes 1 --robust 9 --out ${RUNS}/grasps_robust_bad)
set_tests_properties(cli.collect_grasps_robust_bad PROPERTIES PASS_REGULAR_EXPRESSION "--robust: expected 0..8 px")
# States reached by a search on the network's value: each push the best of 3 by max R.
add_test(NAME cli.collect_grasps_pick_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/grasps_pick)
set_tests_properties(cli.collect_grasps_pick_clean PROPERTIES FIXTURES_SETUP grasps_pick_fresh)
add_test(NAME cli.collect_grasps_pick COMMAND ${MT} collect grasps --scenes 2 --pushes 2 --physics 8 --around 0
         --pick 3 --top 2 --gpn ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --seed 3 --out ${RUNS}/grasps_pick)
set_tests_properties(cli.collect_grasps_pick PROPERTIES FIXTURES_REQUIRED grasps_pick_fresh PASS_REGULAR_EXPRESSION "[1-4] pushes, each the best of up to 3 by the network's max R \\(([3-9]|1[0-2]) simulated\\)")
# --leaning: every state one in which a push tipped an object onto a neighbour, that object the
# target (seed 201's scenes 0-5: 4 such states in 1,642 random pushes).
add_test(NAME cli.collect_grasps_leaning_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/grasps_leaning)
set_tests_properties(cli.collect_grasps_leaning_clean PROPERTIES FIXTURES_SETUP grasps_leaning_fresh)
add_test(NAME cli.collect_grasps_leaning COMMAND ${MT} collect grasps --scenes 6 --pushes 1 --physics 4 --around 0
         --leaning 300 --seed 201 --out ${RUNS}/grasps_leaning)
set_tests_properties(cli.collect_grasps_leaning PROPERTIES FIXTURES_REQUIRED grasps_leaning_fresh PASS_REGULAR_EXPRESSION
                     "collect grasps: [1-9][0-9]* states with an object leaning on a neighbour \\([0-9]+ of them with that object made the target\\), [0-9]+ random pushes")
# --regrasp: every state after the first is the scene a failed grasp left behind (the state a
# planner retries in); the shipped GPN's best grasps are tried first.
add_test(NAME cli.collect_grasps_regrasp_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${RUNS}/grasps_regrasp)
set_tests_properties(cli.collect_grasps_regrasp_clean PROPERTIES FIXTURES_SETUP grasps_regrasp_fresh)
add_test(NAME cli.collect_grasps_regrasp COMMAND ${MT} collect grasps --scenes 2 --pushes 2 --physics 4 --around 0
         --regrasp 8 --gpn ${PROJECT_SOURCE_DIR}/data/models/gpn_l3.pt --config ${PROJECT_SOURCE_DIR}/configs/fingers_soft.json
         --seed 4 --out ${RUNS}/grasps_regrasp)
set_tests_properties(cli.collect_grasps_regrasp PROPERTIES FIXTURES_REQUIRED grasps_regrasp_fresh PASS_REGULAR_EXPRESSION
                     "collect grasps: [1-9][0-9]* states left by a failed grasp \\([1-9][0-9]* grasps run to find them, up to 8 a state\\)")
add_test(NAME cli.collect_grasps_regrasp_not_with_leaning COMMAND ${MT} collect grasps --scenes 1 --regrasp 4 --leaning 10
         --out ${RUNS}/collect_grasps_bad)
set_tests_properties(cli.collect_grasps_regrasp_not_with_leaning PROPERTIES PASS_REGULAR_EXPRESSION "--regrasp: not with --pick or --leaning")
add_test(NAME cli.collect_grasps_leaning_not_with_pick COMMAND ${MT} collect grasps --scenes 1 --leaning 10 --pick 2
         --gpn ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --out ${RUNS}/collect_grasps_bad)
set_tests_properties(cli.collect_grasps_leaning_not_with_pick PROPERTIES PASS_REGULAR_EXPRESSION "--leaning: not with --pick")
add_test(NAME cli.collect_grasps_pick_needs_model COMMAND ${MT} collect grasps --scenes 1 --pick 3 --out ${RUNS}/collect_grasps_bad)
set_tests_properties(cli.collect_grasps_pick_needs_model PROPERTIES PASS_REGULAR_EXPRESSION "--pick: needs --gpn CHECKPOINT")
add_test(NAME cli.collect_grasps_top_needs_model COMMAND ${MT} collect grasps --scenes 1 --top 3 --out ${RUNS}/collect_grasps_bad)
set_tests_properties(cli.collect_grasps_top_needs_model PROPERTIES PASS_REGULAR_EXPRESSION "--top: needs --gpn CHECKPOINT")
# A warm start from the shipped GPN on both folders.
add_test(NAME cli.train_gpn_init COMMAND ${MT} train gpn --data ${RUNS}/collect_grasps,${RUNS}/collect_grasps_top
         --init ${PROJECT_SOURCE_DIR}/data/models/gpn.pt --epochs 1 --batch 16 --out ${RUNS}/gpn_init.pt)
set_tests_properties(cli.train_gpn_init PROPERTIES DEPENDS "cli.collect_grasps;cli.collect_grasps_top"
                     PASS_REGULAR_EXPRESSION "observations from [0-9]+ shards.*train gpn: [0-9]+ training / [0-9]+ held-out attempts")
add_test(NAME cli.train_gpn_rare_bad COMMAND ${MT} train gpn --data ${RUNS}/nowhere --rare-positives -2 --out ${RUNS}/x.pt)
set_tests_properties(cli.train_gpn_rare_bad PROPERTIES PASS_REGULAR_EXPRESSION "--rare-positives: expected a finite number >= 0, got -2")
add_test(NAME cli.robot_check COMMAND ${MT} robot check --emulator --time-scale 5
         --case ${PROJECT_SOURCE_DIR}/data/cases/case001.txt)
set_tests_properties(cli.robot_check PROPERTIES PASS_REGULAR_EXPRESSION "powered on, brakes released: RUNNING.*moved home.*check passed")
# A full dry run of a generated case: emulated controller, simulated D455, perception, MORE.
add_test(NAME cli.robot_run COMMAND ${MT} robot run --emulator --time-scale 10 --budget 20 --threads 2 --out ${RUNS}/robot_run)
set_tests_properties(cli.robot_run PROPERTIES PASS_REGULAR_EXPRESSION "robot run generated-seed1: more-20.*retrieved after.*the target is held")
# A protective stop during the first push: the episode ends, nothing more is sent.
add_test(NAME cli.robot_run_fault COMMAND ${MT} robot run --emulator --time-scale 10 --budget 20 --threads 2 --faults pstop=1 --out ${RUNS}/robot_fault)
set_tests_properties(cli.robot_run_fault PROPERTIES PASS_REGULAR_EXPRESSION "fault after 1 action.*1 program\\(s\\) received, 1 run.*the arm is stopped: protective stop")
add_test(NAME cli.robot_run_bad_file COMMAND ${MT} robot run --emulator --config ${PROJECT_SOURCE_DIR}/tests/robot/data/bad_robot.json --out ${RUNS}/robot_bad)
set_tests_properties(cli.robot_run_bad_file PROPERTIES PASS_REGULAR_EXPRESSION "bad_robot.json: robot.camera.fx: expected a number")
# The real cell: a run needs a calibration, and a build without librealsense2 says so.
add_test(NAME cli.robot_run_real_needs_calibration COMMAND ${MT} robot run --out ${RUNS}/robot_real)
set_tests_properties(cli.robot_run_real_needs_calibration PROPERTIES PASS_REGULAR_EXPRESSION "needs --calibration FILE")
add_test(NAME cli.robot_run_real_camera COMMAND ${MT} robot run --calibration ${RUNS}/calibration.json --out ${RUNS}/robot_real)
set_tests_properties(cli.robot_run_real_camera PROPERTIES DEPENDS cli.robot_calibrate PASS_REGULAR_EXPRESSION "RealSense: ")
add_test(NAME cli.robot_calibrate COMMAND ${MT} robot calibrate --emulator --time-scale 20 --out ${RUNS}/calibration.json)
set_tests_properties(cli.robot_calibrate PROPERTIES PASS_REGULAR_EXPRESSION "board in 18 of 18 images.*position error 0\\.[0-9]+ mm, rotation error 0\\.[0-4]")
add_test(NAME cli.robot_run_calibrated COMMAND ${MT} robot run --emulator --time-scale 10 --budget 20 --threads 2
         --calibration ${RUNS}/calibration.json --out ${RUNS}/robot_run_calibrated)
set_tests_properties(cli.robot_run_calibrated PROPERTIES DEPENDS cli.robot_calibrate PASS_REGULAR_EXPRESSION "retrieved after")
# The recorded frames of the dry run, replayed through the perception.
add_test(NAME cli.robot_perceive COMMAND ${MT} robot perceive --replay ${RUNS}/robot_run --out ${RUNS}/perceive)
set_tests_properties(cli.robot_perceive PROPERTIES DEPENDS cli.robot_run
                     PASS_REGULAR_EXPRESSION "step1: [0-9]+ objects, target at.*perceived [0-9]+ frame")
add_test(NAME cli.robot_perceive_missing COMMAND ${MT} robot perceive --replay ${PROJECT_SOURCE_DIR}/data/cases --out ${RUNS}/perceive_bad)
set_tests_properties(cli.robot_perceive_missing PROPERTIES PASS_REGULAR_EXPRESSION "intrinsics.json: cannot be read")
add_test(NAME cli.robot_bad_faults COMMAND ${MT} robot emulate --faults pstop=1,boom=2)
set_tests_properties(cli.robot_bad_faults PROPERTIES PASS_REGULAR_EXPRESSION "unknown fault 'boom'")

# `ctest -L integration` selects the runs of the program, `-L unit` the GoogleTest suite.
get_property(MORE_CLI_TESTS DIRECTORY PROPERTY TESTS)
set_tests_properties(${MORE_CLI_TESTS} PROPERTIES LABELS integration)
