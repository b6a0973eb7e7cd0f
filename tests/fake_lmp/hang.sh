#!/bin/sh
# A fake lmp that never finishes (for the per-case timeout); leaves its pid in hang.pid in the
# directory it runs in, so a test can check that it was killed.
echo $$ > hang.pid
exec sleep 600
