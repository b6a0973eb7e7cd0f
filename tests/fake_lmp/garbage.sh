#!/bin/sh
# A fake lmp that prints garbage and exits 0: no thermo table, no dump, no printed values.
echo "fake lmp: all is well"
echo "Step no thermo here"
echo "%%% 1 2 3 garbage"
exit 0
