"""The paper's study as a library (Xu & O'Hern's yield-stress measurements, MODEL.md §5): the
study spec and its tasks, the cache of runs and packings, the local pool and the MPI task farm,
per-run records, the estimators, the report's tables and figures, the error-against-CPU-time
analysis, the size dependence over several studies and the bit-for-bit reproduction of recorded
runs. The commands under validation/paper/ are thin argparse fronts over these modules.

Modules (no work at import in any of them):
  spec        the study file's keys, defaults and validation (ranges from granshear's schema)
  tasks       the runs of a study, their scenes and their cache keys
  cache       a study's output directory: its record, run and packing cache, one task's run
  farm        running the tasks: local workers, --task slices, the MPI task farm, progress
  records     per-run records (records.jsonl): what a report and a reproduction read
  estimators  the estimators, pure functions of the measured numbers
  report      a study's tables and report.md from its records; reports compared row by row
  figures     the paper-style figures (Figs. 1-6, the headline Fig. 4 over every size)
  sizes       the size dependence over several reports (combined_sizes.md)
  cost        error against CPU time along each protocol knob (error_vs_cpu.*)
  reproduce   recorded runs rerun and required to give the same bits
  integrators the sheared-scene dt study of the integrator comparison (work_precision)
"""
