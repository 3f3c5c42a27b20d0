"""Output: files written atomically, summaries, Rerun traces and figures."""
