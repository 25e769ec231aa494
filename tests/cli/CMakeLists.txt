# Runs the real sarbench binary (style lesson 9): exit codes, error lines, output shape, no partial files.
set(SB $<TARGET_FILE:sarbench>)
set(CHECK ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake)
set(OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${OUT})

# sarbench_cli_test(NAME EXIT code [STDOUT regex] [STDERR regex] [NO_FILE path] [FILE path [FILE_MATCHES regex]]
#                   [ENV VAR=value...] [NEEDS_DATA] ARGS ...)
# NEEDS_DATA: @DATA@ in ARGS is the shared data folder, read when the test runs ($SARBENCH_DATA, else the folder
# found at configure time); without it the test reports itself skipped.
function(sarbench_cli_test name)
  cmake_parse_arguments(ARG "NEEDS_DATA" "EXIT;STDOUT;STDERR;NO_FILE;FILE;FILE_MATCHES" "ARGS;ENV" ${ARGN})
  string(REPLACE ";" "|" args "${ARG_ARGS}")
  set(prefix "")
  if(ARG_ENV)
    string(REPLACE ";" "|" env "${ARG_ENV}")
    set(prefix "${CMAKE_COMMAND}|-E|env|${env}|")
  endif()
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${prefix}${SB}|${args}" -DEXIT=${ARG_EXIT} "-DSTDOUT=${ARG_STDOUT}"
                   "-DSTDERR=${ARG_STDERR}" "-DNO_FILE=${ARG_NO_FILE}" "-DFILE=${ARG_FILE}"
                   "-DFILE_MATCHES=${ARG_FILE_MATCHES}"
                   "-DNEEDS_DATA=${ARG_NEEDS_DATA}" "-DDATA_DEFAULT=${SARBENCH_DATA_DIR}" -P ${CHECK})
  if(ARG_NEEDS_DATA)
    set_tests_properties(cli.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: ")
  endif()
endfunction()

sarbench_cli_test(help EXIT 0 STDOUT "Subcommands:.*world" ARGS --help)
sarbench_cli_test(version EXIT 0 STDOUT "sarbench [0-9]+\\.[0-9]+\\.[0-9]+ \\(git " ARGS --version)
sarbench_cli_test(world_info_help EXIT 0 STDOUT "--inflate.*metres" ARGS world info --help)
sarbench_cli_test(no_command EXIT 2 STDERR "sarbench: error: usage:" ARGS)
sarbench_cli_test(bad_option EXIT 2 STDERR "sarbench: error: usage:" ARGS world info forest --bogus)
sarbench_cli_test(world_info_generated EXIT 0
  STDOUT "\"schema_version\": 1.*\"effective_m\": 0\\.1,.*\"unknown_policy\": \"free\""
  ARGS world info forest:seed=2,pillars=20,hoops=5,size_x=8,size_y=8 --inflate 0.099)
sarbench_cli_test(world_info_missing EXIT 3 STDERR "sarbench: error: .*nope\\.bt: no such file" ARGS world info nope.bt)
sarbench_cli_test(world_info_bad_param EXIT 2 STDERR "sarbench: error: forest\\.bogus: unknown generator parameter"
  ARGS world info forest:bogus=1)
sarbench_cli_test(world_generate EXIT 0 FILE ${OUT}/gen.bt STDOUT "\"pillars\": 10"
  ARGS world generate forest --seed 4 --param pillars=10 --param hoops=2 --param size_x=6 --param size_y=6 -o ${OUT}/gen.bt)
sarbench_cli_test(world_generate_bad_ext EXIT 3 NO_FILE ${OUT}/gen.ply STDERR "gen\\.ply: cannot write"
  ARGS world generate maze -o ${OUT}/gen.ply)
sarbench_cli_test(world_convert_3dmap_needs_unit_grid EXIT 3 NO_FILE ${OUT}/forest.3dmap STDERR "resolution 1"
  ARGS world convert forest:pillars=2,hoops=0,size_x=4,size_y=4 ${OUT}/forest.3dmap)
sarbench_cli_test(world_render EXIT 0 FILE ${OUT}/slice.png ARGS world render maze:cells_z=1 --z 0.5 -o ${OUT}/slice.png)
# Generated worlds obey --memory-budget (every plane of the load counted) and --resolution.
sarbench_cli_test(world_info_generated_budget EXIT 3
  STDERR "6400 x 6400 x 30 voxels at 0.1 m needs 439 MiB at the peak of its load .3 bit planes of 146 MiB.*at least 0.114 m"
  ARGS world info forest:size_x=640,size_y=640,pillars=0,hoops=0 --inflate 0.1 --memory-budget 300)
sarbench_cli_test(world_info_generated_resolution EXIT 0 STDOUT "\"resolution\": 0.2,.*\"size_voxels\": .[^0-9]*20,[^0-9]*20,[^0-9]*15"
  ARGS world info forest:size_x=4,size_y=4,pillars=2,hoops=0 --resolution 0.2)
sarbench_cli_test(world_info_two_resolutions EXIT 2 STDERR "--resolution: the generator spec .* sets resolution=0.1: give the resolution once"
  ARGS world info forest:size_x=4,size_y=4,resolution=0.1 --resolution 0.2)
sarbench_cli_test(world_generate_budget EXIT 3 NO_FILE ${OUT}/big.bt STDERR "perlin: a grid of 1000 x 1000 x 100 voxels .*65 bit planes"
  ARGS world generate perlin --param size_x=100 --param size_y=100 --param size_z=10 --memory-budget 100 -o ${OUT}/big.bt)
sarbench_cli_test(world_info_output_file EXIT 0 FILE ${OUT}/info.json ARGS world info maze -o ${OUT}/info.json)

# Inputs that are not regular files are refused before reading (/dev/zero was read without end).
sarbench_cli_test(world_info_device EXIT 3 STDERR "sarbench: error: /dev/zero: is not a regular file" ARGS world info /dev/zero)
sarbench_cli_test(bench_suite_device EXIT 3 STDERR "/dev/zero: is not a regular file .*expected a suite file"
  NO_FILE ${OUT}/dev.json ARGS bench /dev/zero -o ${OUT}/dev.json)
sarbench_cli_test(bench_suite_folder EXIT 3 STDERR "suites: is a folder, expected a suite file"
  ARGS bench ${PROJECT_SOURCE_DIR}/tests/data/suites)
sarbench_cli_test(report_table2_device EXIT 3 STDERR "/dev/zero: is not a regular file" ARGS report table2 /dev/zero)
sarbench_cli_test(mission_profile_incomplete EXIT 3 STDERR "bench_report\\.json: front_end: expected an object"
  ARGS mission --world maze --start 1,1,1 --goal 2,2,1 --profile ${PROJECT_SOURCE_DIR}/tests/data/golden/bench_report.json)

# No images is an input error, not every statistic -1 and exit 0.
file(MAKE_DIRECTORY ${OUT}/empty_labels)
sarbench_cli_test(detect_eval_empty_labels EXIT 3 STDERR "empty_labels: no images" NO_FILE ${OUT}/empty_eval.json
  ARGS detect-eval --gt ${OUT}/empty_labels --pred ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_pred.json -o ${OUT}/empty_eval.json)
sarbench_cli_test(dataset_stats_empty_labels EXIT 3 STDERR "empty_labels: no images" ARGS dataset stats --labels ${OUT}/empty_labels)

# Front ends and the optimizer from the command line.
set(SMALL "forest:seed=2,pillars=30,hoops=5,size_x=10,size_y=10,start_x=-4,goal_x=4")
sarbench_cli_test(planners_list EXIT 0 STDOUT "bidir_astar:.*capabilities: optimal grid bidirectional.*--param bidir_astar.alternation=smaller_open"
  ARGS planners)
sarbench_cli_test(plan_solved EXIT 0 FILE ${OUT}/plan.json
  ARGS plan --world ${SMALL} --inflate 0.099 --start -4,0,1 --goal 4,0,1 --planner bidir_astar -o ${OUT}/plan.json)
sarbench_cli_test(plan_start_blocked EXIT 1 STDERR "sarbench: error: astar: start_invalid: start .* outside the map"
  ARGS plan --world ${SMALL} --start -40,0,1 --goal 4,0,1)
sarbench_cli_test(plan_unknown_planner EXIT 2 STDERR "sarbench: error: rrt: unknown planner" NO_FILE ${OUT}/none.json
  ARGS plan --world ${SMALL} --start -4,0,1 --goal 4,0,1 --planner rrt -o ${OUT}/none.json)
sarbench_cli_test(plan_unknown_param EXIT 2 STDERR "unknown parameter 'bogus'"
  ARGS plan --world ${SMALL} --start -4,0,1 --goal 4,0,1 --param astar.bogus=1)
sarbench_cli_test(plan_ego EXIT 0 STDOUT "\"collision_free_full\": true.*\"status\": \"success\""
  ARGS plan --world ${SMALL} --inflate 0.099 --start -4,0,1 --goal 3,0.5,1 --planner astar --optimizer ego
       --param ego.smoothness=reference --param ego.feasibility=reference --sample-rate 5)
sarbench_cli_test(bench_random EXIT 0 STDOUT "\"kind\": \"benchmark\".*\"ratios\".*\"summary\""
  ARGS bench --world maze:cells_z=1 --random-queries 10 --min-distance 2 --planners astar,bidir_astar,dijkstra --jobs 2 --no-progress)
sarbench_cli_test(bench_ego_local EXIT 0 FILE ${OUT}/ego_bench.json
  ARGS bench --world ${SMALL} --inflate 0.099 --local-queries 5 --query-length 3 --planners astar,bidir_astar
       --optimizer ego --init polynomial --no-progress -o ${OUT}/ego_bench.json)
sarbench_cli_test(bench_bad_queries EXIT 3 STDERR "nope\\.csv: no such query file"
  ARGS bench --world ${SMALL} --queries nope.csv --no-progress)

# Detection metrics.
set(DATA ${PROJECT_SOURCE_DIR}/tests/data)
sarbench_cli_test(detect_eval_coco EXIT 0 FILE ${OUT}/de.json STDOUT "maxDets=100 . = 0\\.505"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json -o ${OUT}/de.json)
sarbench_cli_test(detect_eval_bad_box EXIT 3 NO_FILE ${OUT}/de_bad.json STDERR "tiny_coco_pred_bad\\.json: \\[0\\]: expected 'bbox'"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred_bad.json -o ${OUT}/de_bad.json)
sarbench_cli_test(detect_eval_unknown_metric EXIT 2 STDERR "--metric: foo not in .coco,voc07,voc,ultralytics"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --metric foo)
sarbench_cli_test(detect_eval_voc EXIT 0 STDOUT "mAP \\(VOC all-point, IoU >= 0\\.5.* = 0\\.5000"
  ARGS detect-eval --metric voc --gt ${DATA}/voc_gt --pred ${DATA}/voc_pred -o ${OUT}/voc.json)

# The bidirectional lower bound (sarbench analyze bidir).
sarbench_cli_test(analyze_bidir EXIT 0 FILE ${OUT}/bidir.json STDOUT "5 of 5 queries analysed.*mm: expansions / A\\* median"
  ARGS analyze bidir --world ${SMALL} --random-queries 5 --min-distance 4 --planners bidir_astar,mm --param mm.fraction=0.4 -o ${OUT}/bidir.json)
sarbench_cli_test(analyze_bidir_query_sample EXIT 0 FILE ${OUT}/bidir_sample.json STDOUT "3 of 3 queries analysed"
  ARGS analyze bidir --world ${SMALL} --random-queries 10 --min-distance 4 --query-sample 3 --seed 5 --planners mm -o ${OUT}/bidir_sample.json)
sarbench_cli_test(analyze_bidir_segments EXIT 0 FILE ${OUT}/bidir_segments.json STDOUT "segment searches of astar's optimizer on 4 world queries"
  ARGS analyze bidir --world ${SMALL} --inflate 0.099 --local-queries 4 --segments-of astar --init polynomial --segment-param ego.max_vel=1.5 --planners mm -o ${OUT}/bidir_segments.json)
sarbench_cli_test(analyze_bidir_segment_param_alone EXIT 2 STDERR "--segment-param: needs --segments-of"
  ARGS analyze bidir --world ${SMALL} --local-queries 2 --segment-param ego.max_vel=1.5)
sarbench_cli_test(analyze_bidir_segment_param_prefix EXIT 2 STDERR "--segment-param mm.fraction=0.3: expected ego.name=value or astar.param=value"
  ARGS analyze bidir --world ${SMALL} --local-queries 2 --segments-of astar --segment-param mm.fraction=0.3)
sarbench_cli_test(analyze_bidir_not_optimal EXIT 2 STDERR "--planners: 'kino_astar' is not an optimal grid search" NO_FILE ${OUT}/bidir_kino.json
  ARGS analyze bidir --world ${SMALL} --random-queries 5 --planners kino_astar -o ${OUT}/bidir_kino.json)
sarbench_cli_test(analyze_bidir_no_queries EXIT 2 STDERR "analyze bidir: give --queries FILE"
  ARGS analyze bidir --world ${SMALL})
sarbench_cli_test(analyze_bidir_bad_param EXIT 2 STDERR "--param bidir_astar.fraction=0.3: names no planner of --planners"
  ARGS analyze bidir --world ${SMALL} --random-queries 2 --planners mm --param bidir_astar.fraction=0.3)
sarbench_cli_test(analyze_bidir_missing_world EXIT 3 STDERR "nope\\.bt" NO_FILE ${OUT}/bidir_nope.json
  ARGS analyze bidir --world ${OUT}/nope.bt --random-queries 2 -o ${OUT}/bidir_nope.json)

# Suites, shards, merge, Table II, exports and the gate.
set(SUITES ${PROJECT_SOURCE_DIR}/tests/data/suites)
sarbench_cli_test(bench_suite EXIT 0 FILE ${OUT}/suite.json
  ARGS bench ${SUITES}/tiny.json --jobs 2 --no-progress -o ${OUT}/suite.json --table2 ${OUT}/suite_table2.md)
sarbench_cli_test(bench_suite_shard0 EXIT 0 FILE ${OUT}/shard0.json ARGS bench ${SUITES}/tiny.json --shard 0/2 --no-progress -o ${OUT}/shard0.json)
sarbench_cli_test(bench_suite_shard1 EXIT 0 FILE ${OUT}/shard1.json ARGS bench ${SUITES}/tiny.json --shard 1/2 --no-progress -o ${OUT}/shard1.json)
sarbench_cli_test(bench_suite_budget EXIT 0 FILE ${OUT}/budget.json ARGS bench ${SUITES}/tiny_budget.json --no-progress -o ${OUT}/budget.json)
set_tests_properties(cli.bench_suite PROPERTIES FIXTURES_SETUP suite_report)
set_tests_properties(cli.bench_suite_shard0 cli.bench_suite_shard1 PROPERTIES FIXTURES_SETUP suite_shards)
set_tests_properties(cli.bench_suite_budget PROPERTIES FIXTURES_SETUP suite_budget)
sarbench_cli_test(report_merge EXIT 0 FILE ${OUT}/merged.json ARGS report merge ${OUT}/shard0.json ${OUT}/shard1.json -o ${OUT}/merged.json)
set_tests_properties(cli.report_merge PROPERTIES FIXTURES_REQUIRED suite_shards FIXTURES_SETUP suite_merged)
sarbench_cli_test(report_merge_other_suite EXIT 3 STDERR "budget.json: another suite" NO_FILE ${OUT}/merged_bad.json
  ARGS report merge ${OUT}/shard0.json ${OUT}/budget.json -o ${OUT}/merged_bad.json)
set_tests_properties(cli.report_merge_other_suite PROPERTIES FIXTURES_REQUIRED "suite_shards;suite_budget")
sarbench_cli_test(report_table2 EXIT 0 STDOUT "Table II of the seed paper.*bidir_astar" FILE ${OUT}/table2.csv
  ARGS report table2 ${OUT}/merged.json --csv ${OUT}/table2.csv)
sarbench_cli_test(report_export EXIT 0 FILE ${OUT}/arena.db ARGS report export ${OUT}/merged.json --plannerarena ${OUT}/arena.db --gbench ${OUT}/gbench.json)
sarbench_cli_test(report_compare EXIT 0 STDOUT "configuration.*maze.*dijkstra" ARGS report compare ${OUT}/suite.json ${OUT}/merged.json)
sarbench_cli_test(report_not_a_report EXIT 3 STDERR "bad_key.json: expected a benchmark report" ARGS report table2 ${SUITES}/bad_key.json)
set_tests_properties(cli.report_table2 cli.report_export cli.report_compare PROPERTIES FIXTURES_REQUIRED "suite_merged;suite_report")
sarbench_cli_test(gate_pass EXIT 0 STDOUT "gate passed" ARGS gate --baseline ${OUT}/suite.json --current ${OUT}/merged.json)
sarbench_cli_test(gate_fail EXIT 1 STDOUT "dijkstra . success_rate .* regressed.*gate FAILED" STDERR "regressed or missing"
  ARGS gate --baseline ${OUT}/suite.json --current ${OUT}/budget.json)
sarbench_cli_test(gate_timing_rule EXIT 3 STDERR "timing_rule.json.metrics.0..metric: 'time_s' is a timing"
  ARGS gate --baseline ${OUT}/suite.json --current ${OUT}/suite.json --rules ${SUITES}/timing_rule.json)
set_tests_properties(cli.gate_pass cli.gate_fail cli.gate_timing_rule PROPERTIES FIXTURES_REQUIRED "suite_merged;suite_report;suite_budget")
sarbench_cli_test(bench_bad_suite EXIT 3 STDERR "bad_key.json.planners.0..optimzer: unknown key" NO_FILE ${OUT}/bad.json
  ARGS bench ${SUITES}/bad_key.json -o ${OUT}/bad.json)
sarbench_cli_test(bench_missing_suite EXIT 3 STDERR "nope.json: no such suite file" ARGS bench nope.json)
sarbench_cli_test(bench_print_suite EXIT 0 STDOUT "\"name\": \"table2\"" ARGS bench --print-suite)
sarbench_cli_test(bench_bad_shard EXIT 2 STDERR "--shard: expected i/N with 0 <= i < N" ARGS bench ${SUITES}/tiny.json --shard 2/2)
sarbench_cli_test(bench_suite_and_world EXIT 2 STDERR "give a SUITE or --world, not both" ARGS bench ${SUITES}/tiny.json --world maze)
# Inside a Slurm array the shard comes from --shard alone (a resubmitted index must keep its count).
sarbench_cli_test(bench_slurm_shard EXIT 0 STDOUT "\"shards\": .[^0-9]*1,[^0-9]*4" ENV SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=1
  ARGS bench ${SUITES}/tiny.json --shard 1/4 --no-progress)
sarbench_cli_test(bench_slurm_no_shard EXIT 0 STDOUT "\"shards\": .[^0-9]*0,[^0-9]*1" STDERR "SLURM_ARRAY_TASK_ID is 2 but --shard is not given"
  ENV SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 ARGS bench ${SUITES}/tiny.json --no-progress)
sarbench_cli_test(report_merge_partial EXIT 1 STDERR "report merge: 12 of 24 runs are missing: shard 1/2 none: finish those shards" NO_FILE ${OUT}/merged_partial.json
  ARGS report merge ${OUT}/shard0.json -o ${OUT}/merged_partial.json)
sarbench_cli_test(report_merge_allow_partial EXIT 0 STDERR "12 of 24 runs are missing: shard 1/2 none .matrix.complete is false" STDOUT "\"complete\": false"
  ARGS report merge ${OUT}/shard0.json --allow-partial)
sarbench_cli_test(report_diff_same EXIT 0 STDOUT "agree in every deterministic field" ARGS report diff ${OUT}/suite.json ${OUT}/merged.json)
sarbench_cli_test(report_diff_other EXIT 1 STDOUT "/runs/0/metrics/expansions: [0-9]+ vs 100" STDERR "report diff: .* differences between"
  ARGS report diff ${OUT}/suite.json ${OUT}/budget.json)
set_tests_properties(cli.report_merge_partial cli.report_merge_allow_partial PROPERTIES FIXTURES_REQUIRED suite_shards)
set_tests_properties(cli.report_diff_same cli.report_diff_other PROPERTIES FIXTURES_REQUIRED "suite_merged;suite_report;suite_budget")

# Figures (matplotlib through /usr/bin/python3).
add_test(NAME cli.plot_every_kind_deterministic
         COMMAND ${CMAKE_COMMAND} -DSB=${SB} -DDATA=${PROJECT_SOURCE_DIR}/tests/data/reports -DOUT=${OUT}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_plots.cmake)
sarbench_cli_test(plot_missing_matplotlib EXIT 1 STDERR "matplotlib is missing: install python3-matplotlib"
  ENV SARBENCH_PYTHON=/bin/false ARGS plot bidir ${PROJECT_SOURCE_DIR}/tests/data/reports/bench_ego.json -o ${OUT}/plots_nompl)
# `plot all` on a plan without the optimizer draws the front-end path and says it skipped the profiles.
sarbench_cli_test(plan_front_end_only EXIT 0 FILE ${OUT}/plan_noopt.json
  ARGS plan --world forest:seed=1 --start=-5,0,1 --goal=5,0,1 --planner astar -o ${OUT}/plan_noopt.json)
set_tests_properties(cli.plan_front_end_only PROPERTIES FIXTURES_SETUP plan_noopt)
sarbench_cli_test(plot_all_front_end_only EXIT 0 STDERR "skipped the profiles figure: no optimized trajectory"
  FILE ${OUT}/plots_noopt/data/plan_noopt_trajectory.json
  FILE_MATCHES "\"path\": .. +.. +-?[0-9].*\"samples\": ..,.*\"title\": \"astar .front end only.\""
  ARGS plot all ${OUT}/plan_noopt.json --format png -o ${OUT}/plots_noopt)
set_tests_properties(cli.plot_all_front_end_only PROPERTIES FIXTURES_REQUIRED plan_noopt)
sarbench_cli_test(plot_wrong_report EXIT 3 STDERR "plan_ego.json: the bidir figure reads a 'benchmark' report, this is 'plan'"
  ARGS plot bidir ${PROJECT_SOURCE_DIR}/tests/data/reports/plan_ego.json -o ${OUT}/plots_wrong)
sarbench_cli_test(plot_unknown_kind EXIT 2 STDERR "unknown figure kind 'pie'"
  ARGS plot pie ${PROJECT_SOURCE_DIR}/tests/data/reports/plan_ego.json -o ${OUT}/plots_wrong)
sarbench_cli_test(detect_eval_bootstrap EXIT 0 FILE ${OUT}/coco_boot.json
  ARGS detect-eval --gt ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_gt.json --pred ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_pred.json --bootstrap 20 -o ${OUT}/coco_boot.json)
sarbench_cli_test(detect_eval_voc_xml EXIT 0 STDOUT "person: AP = 1.0000 .1 positives"
  ARGS detect-eval --metric voc --gt ${PROJECT_SOURCE_DIR}/tests/data/voc_xml --pred ${PROJECT_SOURCE_DIR}/tests/data/voc_xml_pred -o ${OUT}/voc_xml.json)
sarbench_cli_test(detect_eval_voc_xml_bad EXIT 3 STDERR "img2.xml: object 1: expected a number in <ymin>" NO_FILE ${OUT}/voc_bad.json
  ARGS detect-eval --metric voc --gt ${PROJECT_SOURCE_DIR}/tests/data/voc_xml_bad --pred ${PROJECT_SOURCE_DIR}/tests/data/voc_xml_pred -o ${OUT}/voc_bad.json)

# COCO mode counts VOC difficult boxes as pycocotools does; --ignore-difficult ignores them (AP50 0.505 -> 1).
sarbench_cli_test(detect_eval_coco_difficult_counts EXIT 0 STDOUT "IoU=0\\.50 +. area= +all . maxDets=100 . = 0\\.505"
  STDERR "1 ground truths are marked difficult"
  ARGS detect-eval --gt ${PROJECT_SOURCE_DIR}/tests/data/voc_xml --pred ${PROJECT_SOURCE_DIR}/tests/data/voc_xml_pred -o ${OUT}/coco_diff.json)
sarbench_cli_test(detect_eval_coco_ignore_difficult EXIT 0 STDOUT "IoU=0\\.50 +. area= +all . maxDets=100 . = 1\\.000"
  ARGS detect-eval --gt ${PROJECT_SOURCE_DIR}/tests/data/voc_xml --pred ${PROJECT_SOURCE_DIR}/tests/data/voc_xml_pred --ignore-difficult -o ${OUT}/coco_igdiff.json)
# The summary is pycocotools' own lines, with the maxDets each stat used.
sarbench_cli_test(detect_eval_coco_summary_lines EXIT 0 STDOUT "AR. @. IoU=0\\.50:0\\.95 . area=   all . maxDets=  2 . = "
  ARGS detect-eval --gt ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_gt.json --pred ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_pred.json --max-dets 2 20 200 -o ${OUT}/coco_lines.json)

# Every output is checked before any work: a bad second path leaves no first output behind.
set(NOT_A_FOLDER ${PROJECT_SOURCE_DIR}/tests/data/tiny_coco_gt.json)
sarbench_cli_test(detect_bad_report_path EXIT 3 STDERR "x\\.json: cannot be written: .*tiny_coco_gt\\.json is not a folder"
  NO_FILE ${OUT}/early_preds.json
  ARGS detect --detector hog --images ${PROJECT_SOURCE_DIR}/tests/data/onnx_images -o ${OUT}/early_preds.json --report ${NOT_A_FOLDER}/x.json)
sarbench_cli_test(bench_bad_table2_path EXIT 3 STDERR "t\\.md: cannot be written" NO_FILE ${OUT}/early_bench.json
  ARGS bench ${PROJECT_SOURCE_DIR}/tests/data/suites/tiny.json --no-progress --table2 ${NOT_A_FOLDER}/t.md -o ${OUT}/early_bench.json)
sarbench_cli_test(dataset_convert_bad_output EXIT 3 STDERR "tiny_coco_gt\\.json/out: cannot be written"
  ARGS dataset convert --labels ${PROJECT_SOURCE_DIR}/tests/data/voc_xml --to yolo -o ${NOT_A_FOLDER}/out)
# A missing or broken cascade is sarbench's one line, not OpenCV's log first.
sarbench_cli_test(detect_haar_missing_cascade EXIT 3 STDERR "^sarbench: error: .*nope\\.xml: no such Haar cascade file"
  ARGS detect --detector haar --cascade ${OUT}/nope.xml --images ${PROJECT_SOURCE_DIR}/tests/data/onnx_images -o ${OUT}/haar.json)
sarbench_cli_test(detect_haar_bad_cascade EXIT 3 STDERR "^sarbench: error: .*tiny_coco_gt\\.json: cannot load the Haar cascade"
  NO_FILE ${OUT}/haar.json
  ARGS detect --detector haar --cascade ${NOT_A_FOLDER} --images ${PROJECT_SOURCE_DIR}/tests/data/onnx_images -o ${OUT}/haar.json)

# Detection: every metric, dataset tools, detectors.
sarbench_cli_test(detect_eval_ultralytics EXIT 0 STDOUT "Ultralytics-style metrics.*all +2 +2" FILE ${OUT}/ul.json
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --metric ultralytics -o ${OUT}/ul.json)
sarbench_cli_test(detect_eval_threshold_and_errors EXIT 0 STDOUT "At confidence >= 0\\.3.*TP 1, FP 1, FN 1.*1 missed, 1 false positives"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --conf 0.3 -o ${OUT}/thr.json)
sarbench_cli_test(detect_eval_area_range EXIT 0 STDOUT "area=tiny . = "
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --area-range tiny:0:256 -o ${OUT}/area.json)
sarbench_cli_test(detect_eval_bad_area_range EXIT 2 STDERR "--area-range: 'tiny:9': expected name:min:max"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --area-range tiny:9)
sarbench_cli_test(detect_eval_unknown_class EXIT 2 STDERR "--classes: 'unicorn' is not a class of the ground truth" NO_FILE ${OUT}/cls.json
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --classes unicorn -o ${OUT}/cls.json)
sarbench_cli_test(detect_eval_missing_pred EXIT 3 STDERR "nope\\.json: cannot open" NO_FILE ${OUT}/np.json
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${OUT}/nope.json -o ${OUT}/np.json)
sarbench_cli_test(detect_eval_draw_needs_images EXIT 2 STDERR "--draw: drawing needs the images" NO_FILE ${OUT}/dr.json
  ARGS detect-eval --gt ${DATA}/voc_xml --pred ${DATA}/voc_xml_pred --draw ${OUT}/drawn -o ${OUT}/dr.json)
sarbench_cli_test(dataset_stats EXIT 0 STDOUT "1 images .0 without objects., 2 boxes .1 difficult." FILE ${OUT}/stats.json
  ARGS dataset stats --labels ${DATA}/voc_xml -o ${OUT}/stats.json)
sarbench_cli_test(dataset_split EXIT 0 STDOUT "train: 1 images" FILE ${OUT}/split/split.json
  ARGS dataset split --labels ${DATA}/voc_xml --ratios 0.5,0.5 --seed 3 -o ${OUT}/split)
sarbench_cli_test(dataset_split_bad_ratios EXIT 2 STDERR "--ratios: the ratios sum to 1\\.1" NO_FILE ${OUT}/split_bad/train.txt
  ARGS dataset split --labels ${DATA}/voc_xml --ratios 0.7,0.2,0.2 -o ${OUT}/split_bad)
sarbench_cli_test(dataset_convert_coco EXIT 0 STDOUT "voc-xml -> coco: 1 images, 2 boxes" FILE ${OUT}/voc_xml.coco.json
  ARGS dataset convert --labels ${DATA}/voc_xml --to coco -o ${OUT}/voc_xml.coco.json)
sarbench_cli_test(dataset_convert_yolo_needs_sizes EXIT 3 STDERR "YOLO output needs the image size" NO_FILE ${OUT}/txt_yolo
  ARGS dataset convert --labels ${DATA}/voc_gt --to yolo -o ${OUT}/txt_yolo)
sarbench_cli_test(detect_onnx_yolov5 EXIT 0 STDOUT "2 detections on 1 images" FILE ${OUT}/onnx_preds.json
  ARGS detect --detector onnx:${DATA}/onnx/yolov5_tiny.onnx --input-size 64 --images ${DATA}/onnx_images
       -o ${OUT}/onnx_preds.json --report ${OUT}/onnx_report.json --draw ${OUT}/onnx_drawn)
sarbench_cli_test(detect_onnx_rtdetr_operator EXIT 3 STDERR "cannot import operator 'GridSample'.*PaddleDetection.*detect-eval" NO_FILE ${OUT}/grid.json
  ARGS detect --detector onnx:${DATA}/onnx/gridsample.onnx --images ${DATA}/onnx_images -o ${OUT}/grid.json)
# An image smaller than HOG's window (128 x 96) is searched and has nobody in it (it crashed OpenCV 4.6).
sarbench_cli_test(detect_hog_small_image EXIT 0 STDOUT "hog: 0 detections on 1 images" FILE ${OUT}/hog_small.json
  ARGS detect --detector hog --images ${DATA}/onnx_images -o ${OUT}/hog_small.json)
sarbench_cli_test(detect_unknown_detector EXIT 2 STDERR "--detector: 'yolo9000' is not a detector" ARGS detect --detector yolo9000 --images ${DATA}/onnx_images -o ${OUT}/x.json)

# End to end on the shared detection fixtures (skipped, visibly, without them).
set(DET @DATA@/detection)
sarbench_cli_test(coco128_detect_hog NEEDS_DATA EXIT 0 STDOUT "hog: [0-9]+ detections on 16 images" FILE ${OUT}/c128_hog.json
  ARGS detect --detector hog --images ${DET}/coco128/images/train2017 --gt ${DET}/coco128/labels/train2017 --limit 16
       -o ${OUT}/c128_hog.json --report ${OUT}/c128_hog_report.json)
set_tests_properties(cli.coco128_detect_hog PROPERTIES FIXTURES_SETUP c128_hog)
sarbench_cli_test(coco128_detect_eval_person NEEDS_DATA EXIT 0 STDOUT "Average Precision.*At confidence" FILE ${OUT}/c128_eval.json
  ARGS detect-eval --gt ${DET}/coco128/labels/train2017 --pred ${OUT}/c128_hog.json --classes person --conf 0
       --draw ${OUT}/c128_drawn -o ${OUT}/c128_eval.json)
set_tests_properties(cli.coco128_detect_eval_person PROPERTIES FIXTURES_REQUIRED c128_hog)
# Without --images, the split lists the images where it found them (YOLO's images/ beside labels/).
sarbench_cli_test(coco128_split_image_paths NEEDS_DATA EXIT 0 FILE ${OUT}/c128_split/train.txt
  FILE_MATCHES "^[^ ]*/images/train2017/0000000000[0-9]+\\.jpg"
  ARGS dataset split --labels ${DET}/coco128/labels/train2017 -o ${OUT}/c128_split)
sarbench_cli_test(coco128_stats NEEDS_DATA EXIT 0 STDOUT "128 images .2 without objects., 929 boxes" ARGS dataset stats --labels ${DET}/coco128/labels/train2017 -o ${OUT}/c128_stats.json)
sarbench_cli_test(voc_toy_voc07_from_yolo NEEDS_DATA EXIT 0 STDOUT "cat: AP = 0\\.8864"
  ARGS detect-eval --metric voc07 --gt ${DET}/voc-toy/gts_vocpascal_format --pred ${DET}/voc-toy/dets_classid_rel_xcycwh
       --pred-format yolo --names ${DET}/voc-toy/voc.names --images ${DET}/voc-toy/images -o ${OUT}/vt.json)
sarbench_cli_test(coco_val2014_ultralytics NEEDS_DATA EXIT 0 STDOUT "Ultralytics-style" FILE ${OUT}/val_ul.json
  ARGS detect-eval --gt ${DET}/coco-val2014-100/instances_val2014_100.json --pred ${DET}/coco-val2014-100/fakebbox100_results.json
       --metric ultralytics -o ${OUT}/val_ul.json)

# Settings that reach the run (issue: every setting a report records is the setting that ran).
sarbench_cli_test(planners_lists_ego_params EXIT 0 STDOUT "ego:.*--param ego.max_evaluations=20000.*--param ego.segment_snap=0.5"
  ARGS planners)
sarbench_cli_test(plan_bad_ompl_value_is_usage EXIT 2 STDERR "ompl:RRT.range" NO_FILE ${OUT}/bad_ompl.json
  ARGS plan --world ${SMALL} --start -4,0,1 --goal 4,0,1 --planner ompl:RRT --param ompl:RRT.range=abc -o ${OUT}/bad_ompl.json)
sarbench_cli_test(world_generate_perlin_default_seed EXIT 0 STDOUT "\"seed\": 127"
  ARGS world generate perlin --param size_x=4 --param size_y=4 --param size_z=1 -o ${OUT}/perlin.bt)
sarbench_cli_test(plan_ego_snap_radius EXIT 0 STDOUT "\"start_snapped\": true.*\"status\": \"success\""
  ARGS plan --world ${SMALL} --inflate 0.3 --start -1,0,1 --goal 3,0.5,1 --planner astar --optimizer ego --snap-radius 1)
sarbench_cli_test(plan_ego_budget EXIT 1 STDERR "front_end_failed"
  ARGS plan --world ${SMALL} --inflate 0.099 --start -4,0,1 --goal 3,0.5,1 --planner astar --optimizer ego --budget 5)
sarbench_cli_test(plan_polynomial_segment_search_is_the_planner EXIT 2 STDERR "segment search"
  ARGS plan --world ${SMALL} --start -4,0,1 --goal 3,0.5,1 --planner astar --optimizer ego --init polynomial --segment-search dijkstra)
# Replay: committed reports rerun from the report alone, every deterministic field equal.
sarbench_cli_test(replay_golden EXIT 0 STDOUT "\"differences\": \\[\\]" ARGS replay ${PROJECT_SOURCE_DIR}/tests/data/golden/bench_report.json)
sarbench_cli_test(replay_gate_baseline EXIT 0 STDOUT "\"compared\": 211.*\"differences\": \\[\\]"
  ARGS replay ${PROJECT_SOURCE_DIR}/results/gate/baseline.json --jobs 2)
sarbench_cli_test(replay_bad_runs EXIT 2 STDERR "--runs: expected run indices"
  ARGS replay ${PROJECT_SOURCE_DIR}/tests/data/golden/bench_report.json --runs 1,x)
# The gate under load: two busy loops per core, and the gate still passes (load-independent verdicts).
add_test(NAME cli.gate_under_load
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gate_under_load.sh ${SB} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.gate_under_load PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# Stored trajectories, re-checked against the world.
sarbench_cli_test(bench_save_trajectories EXIT 0 FILE ${OUT}/traj.json STDOUT ""
  ARGS bench --world ${SMALL} --inflate 0.099 --local-queries 4 --query-length 3 --planners astar --optimizer ego
       --save-trajectories --no-progress -o ${OUT}/traj.json)
sarbench_cli_test(verify_needs_trajectories EXIT 3 STDERR "stores no trajectory"
  ARGS verify ${PROJECT_SOURCE_DIR}/tests/data/golden/bench_report.json)
sarbench_cli_test(verify_saved_trajectories EXIT 0 STDOUT "\"disagreements\": 0" ARGS verify ${OUT}/traj.json)
set_tests_properties(cli.bench_save_trajectories PROPERTIES FIXTURES_SETUP saved_trajectories)
set_tests_properties(cli.verify_saved_trajectories PROPERTIES FIXTURES_REQUIRED saved_trajectories)
# Outputs: a folder as -o names the reason; an input error leaves no journal behind.
sarbench_cli_test(output_is_a_folder EXIT 3 STDERR "cannot move the output into place: it is a folder"
  ARGS world info maze -o ${OUT})
file(WRITE ${OUT}/bad_world_suite.json "{\"name\": \"bad\", \"worlds\": [{\"source\": \"${OUT}/no_such.bt\", \"queries\": {\"random\": 2}}], \"planners\": [{\"planner\": \"astar\"}]}")
sarbench_cli_test(bench_input_error_leaves_no_journal EXIT 3 STDERR "no_such\\.bt" NO_FILE ${OUT}/bad_world.json.journal.jsonl
  ARGS bench ${OUT}/bad_world_suite.json --no-progress -o ${OUT}/bad_world.json)
# detect-eval options out of range are usage errors (NaN thresholds gave AP 1.0; --max-dets -5 crashed).
sarbench_cli_test(detect_eval_nan_iou EXIT 2 STDERR "--iou-thresholds: expected IoU thresholds in .0, 1., got nan"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --iou-thresholds nan)
sarbench_cli_test(detect_eval_iou_above_one EXIT 2 STDERR "--iou-thresholds"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --iou-thresholds 0.5,1.5)
sarbench_cli_test(detect_eval_negative_max_dets EXIT 2 STDERR "--max-dets: expected positive counts"
  ARGS detect-eval --gt ${DATA}/tiny_coco_gt.json --pred ${DATA}/tiny_coco_pred.json --max-dets -5)
# Human summaries: a command writing -o says on stderr what it did; --quiet silences it.
sarbench_cli_test(plan_summary EXIT 0 FILE ${OUT}/plan_summary.json
  STDERR "info: bidir_astar: solved, [0-9.]+ m, [0-9]+ expansions, [0-9.]+ ms; wrote .*plan_summary\\.json"
  ARGS plan --world ${SMALL} --inflate 0.099 --start -4,0,1 --goal 4,0,1 --planner bidir_astar -o ${OUT}/plan_summary.json)
sarbench_cli_test(plan_quiet EXIT 0 FILE ${OUT}/plan_quiet.json STDERR "^$"
  ARGS --quiet plan --world ${SMALL} --inflate 0.099 --start -4,0,1 --goal 4,0,1 --optimizer ego -o ${OUT}/plan_quiet.json)
sarbench_cli_test(world_info_unknown_warning NEEDS_DATA EXIT 0 STDERR "most voxels \\(75 %\\) are unknown.*--unknown occupied"
  ARGS world info @DATA@/worlds/octomap/fr_079.bt -o ${OUT}/fr_079_info.json)
# The warning, had it come, would precede the summary line.
sarbench_cli_test(world_info_unknown_occupied_no_warning NEEDS_DATA EXIT 0 STDERR "^sarbench: info: [^ ]*fr_079\\.bt: "
  ARGS world info @DATA@/worlds/octomap/fr_079.bt --unknown occupied -o ${OUT}/fr_079_info_occ.json)
# Every example of the README's command table, as written (about 90 s, most of it the DA1 example).
add_test(NAME cli.readme_examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples.sh ${SB} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.readme_examples PROPERTIES RUN_SERIAL TRUE TIMEOUT 400 SKIP_REGULAR_EXPRESSION "SKIPPED: ")
# A mission's log line gives the simulated mission duration and the simulator's wall time, in seconds.
sarbench_cli_test(bench_mission_summary_line EXIT 0 FILE ${OUT}/mission_tiny.json
  STDERR "mission: 2/2 succeeded, median mission duration [0-9.]+ s .simulated in [0-9.]+ m?s."
  ARGS bench ${PROJECT_SOURCE_DIR}/tests/data/suites/mission_tiny.json --no-progress -o ${OUT}/mission_tiny.json)
# Safe defaults: without --inflate a mission inflates by the vehicle's radius and reaches the goal (with
# --inflate 0 this crossing collides); --optimizer ego is accepted.
sarbench_cli_test(mission_default_inflation_reaches EXIT 0 STDOUT "\"inflation_source\": \"radius_m \\(default\\)\".*\"inflate_m\": 0\\.15"
  ARGS mission --world forest:seed=2 --start=-18,0,1 --goal=19,0,1 --planner bidir_astar --optimizer ego)
# OMPL's informed samplers run inside Eigen code that Open3D also exports: libompl must lead the lookup
# order (cmake/SarbenchHelpers.cmake), or BIT* crashes in its first call (signal 11, every run).
sarbench_cli_test(plan_bitstar EXIT 0 STDERR "ompl:BITstar: solved"
  ARGS plan --world forest:seed=2 --start=-5,0,1 --goal=-2,1,1 --snap-radius 1 --planner ompl:BITstar -o ${OUT}/bitstar.json)
add_test(NAME cli.ompl_first_in_lookup_order
         COMMAND sh -c "readelf -d \"$1\" | grep -m1 NEEDED | grep -q libompl" sh $<TARGET_FILE:sarbench>)
# One mission per front-end family (grid: mission_default_inflation_reaches). A sampling front end flies
# with its path simplified by default (raw RRT paths wander), recorded among its parameters.
sarbench_cli_test(mission_kinodynamic_reaches EXIT 0 STDOUT "\"planner\": \"kino_astar\".*\"status\": \"reached\""
  ARGS mission --world forest:seed=1 --start=-18,0,1 --goal=-8,0,1 --planner kino_astar)
sarbench_cli_test(mission_sampling_simplifies_and_reaches EXIT 0
  STDOUT "\"simplify\": \"true\".*\"status\": \"reached\""
  ARGS mission --world forest:seed=1 --start=-18,0,1 --goal=-8,0,1 --planner ompl:RRTConnect)
# A plan into the optimizer inflates by EGO's 0.099 m unless --inflate says otherwise; the map that ran
# (its blocked voxels) changes with it.
sarbench_cli_test(plan_ego_default_inflation EXIT 0
  STDOUT "\"inflation_source\": \"EGO's 0\\.099 m.*\"blocked_voxels\": 450281,.*\"requested_m\": 0\\.099"
  ARGS plan --world forest:seed=1 --start=-5,0,1 --goal=5,0,1 --planner astar --optimizer ego)
sarbench_cli_test(plan_ego_no_inflation EXIT 0
  STDOUT "\"inflation_source\": \"--inflate\".*\"blocked_voxels\": 144001,.*\"requested_m\": 0\\.0"
  ARGS plan --world forest:seed=1 --start=-5,0,1 --goal=5,0,1 --planner astar --optimizer ego --inflate 0)
sarbench_cli_test(mission_no_inflation_collides EXIT 1 STDERR "mission: collision"
  ARGS mission --world forest:seed=2 --start=-18,0,1 --goal=19,0,1 --planner bidir_astar --inflate 0)
# Did you mean: a misspelt command or planner names the nearest ones.
sarbench_cli_test(misspelt_command EXIT 2 STDERR "sarbench: error: plann: not a command \\(did you mean plan or planners\\?\\)" ARGS plann)
sarbench_cli_test(misspelt_planner EXIT 2 STDERR "bidir_astr: unknown planner \\(did you mean bidir_astar\\?\\)"
  ARGS plan --world ${SMALL} --start -4,0,1 --goal 4,0,1 --planner bidir_astr)
