"""Tools of ssm-sim: MCAP recorder node, bag library and repair, analysis and figures, launcher, topic tool, headless core loop, benchmark."""
