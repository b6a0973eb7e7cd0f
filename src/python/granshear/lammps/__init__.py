"""granshear against LAMMPS: the library behind validation/lammps/ (the oracle comparisons and
the speed benchmark) and tests/golden/regenerate.py.

- runner: finding and running `lmp` (and granshear), its failures, exit statuses, timeouts and
  process groups;
- data: granshear's data files (MODEL.md §2b), LAMMPS dumps and thermo output, read and edited;
- inputs: the LAMMPS input writers of this model (MODEL.md §7): one pair set-up, one periodic
  NVE run, one walled shear run, one state-forces evaluation, and the tabulated quench;
- compare: what several comparison commands share (their command line, crash handling, result
  table, the kinetic stress part, one state's forces against LAMMPS);
- speed: the speed benchmark's library part (rows, start files, tiling, cache, tables).

Importing any of them does no work: no file is read and no program is run.
"""
