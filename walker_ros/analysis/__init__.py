"""Analysis of recorded runs (bags of the node stack, walker_sim output): tables, plots, reports."""
