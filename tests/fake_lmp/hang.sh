#!/bin/sh
# A fake lmp that never finishes (for the per-case timeout).
exec sleep 600
