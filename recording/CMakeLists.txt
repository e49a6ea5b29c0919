# recording: see docs/architecture.md
