#!/bin/sh
# A fake lmp that fails at once: exits 7 after one line on stderr, whatever it is asked.
echo "fake lmp: cannot start" >&2
exit 7
