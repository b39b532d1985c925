# Every results page under docs/ and how it is made: `make results` (srl pages) runs each page's report from
# the archive (results/<collection>/); `srl pages check=true` (in make test) compares what it makes with the
# committed pages, byte for byte.
pages:
  - page: docs/results/ground_truth.md
    report: ["archive=[results/ground_truth]", "out=docs/results/ground_truth", "markdown=docs/results/ground_truth.md"]
  - page: docs/results/learners.md
    report: ["archive=[results/ground_truth,results/ground_truth_sac,results/sac_alpha005,results/sac]",
             "out=docs/results/learners", "markdown=docs/results/learners.md"]
  - page: docs/results/recommended.md
    report: ["archive=[results/recommended]", "out=docs/results/recommended",
             "markdown=docs/results/recommended.md"]
  - page: docs/results/rq1.md
    report: ["archive=[results/rq1]", "out=docs/results/rq1", "markdown=docs/results/rq1.md"]
  - page: docs/results/rq1_recommended.md
    report: ["archive=[results/rq1_recommended,results/recommended]", "out=docs/results/rq1_recommended",
             "markdown=docs/results/rq1_recommended.md"]
# Pages whose runs were made before the archive existed, on machines whose outputs/ are gone: kept as they were
# measured, each saying so at its top; no number on them can be re-derived.
lost:
  - docs/results.md
  - docs/results/baselines.md
  - docs/results/baselines_pendulum.md
  - docs/results/calibration.md
  - docs/results/curriculum.md
  - docs/results/gym.md
  - docs/results/l_shape_gated_curriculum.md
  - docs/results/large_square_candidates.md
  - docs/results/memory_room.md
  - docs/results/reward_options.md
  - docs/results/reward_variation.md
  - docs/results/rq2.md
  - docs/results/rq2_recurrent.md
  - docs/results/t_maze.md
  - docs/results/tune_weights.md
  - docs/results/tune_weights_seeds.md
