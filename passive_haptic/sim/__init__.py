"""The simulation: the recorded signal table (`recording`), the 1 kHz loop (`runner`) and its
plain reference implementation (`reference`)."""
