"""The `spacearm` command line: load a scenario, build the options, run, render. Thin by design: the work
is in `runner`, `batch` and `bench`, the output in `report`. The commands register on `app.app`, in the
order `--help` lists them."""

import gc

# No garbage collection while the commands' modules load (numba and the planners, some 100 000 objects
# that live until exit); the console script then keeps it off until its kernels are loaded and freezes
# what exists (`app.begin_start_up`). An importing process gets its collector back as it was.
_collecting = gc.isenabled()
gc.disable()
try:
    # isort: off
    from spacearm_cli.cli import plan_commands, study_commands, batch_command
    from spacearm_cli.cli import scenarios_command as scenarios_command
    from spacearm_cli.cli import view_command as view_command
    from spacearm_cli.cli import schema_command as schema_command
    from spacearm_cli.cli import warmup_command as warmup_command
    from spacearm_cli.cli.app import app, main

    # isort: on
finally:
    if _collecting:
        gc.enable()

__all__ = ["app", "batch_command", "main", "plan_commands", "study_commands"]
