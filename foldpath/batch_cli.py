"""Sub-commands added by later capabilities (batch, stats)."""


def add_batch_commands(sub) -> None:
    return None
