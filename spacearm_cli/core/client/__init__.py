"""A client spacecraft to capture: its free-tumbling motion (`motion`)."""
