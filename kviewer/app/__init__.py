"""The PySide6 + pyvistaqt desktop app. Thin: it edits a SessionModel and shows results."""
