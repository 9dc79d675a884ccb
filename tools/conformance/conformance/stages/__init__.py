"""Stage runners: one module per stage, each `run(ctx, spec) -> list[Row]`."""
