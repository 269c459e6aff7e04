"""Service life of the springs on a line: duty cycle in, damage per year and life in years out."""
