"""Measurements behind the report's statements: mechanisms from recorded signals, the slide
geometry and the tilted-wall bound."""
