"""Virtual environments: what the handle touches (walls) and who holds it (scripted operators)."""
