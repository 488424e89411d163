# firmware: see docs/architecture.md. Targets are added by the issue that builds this room.
