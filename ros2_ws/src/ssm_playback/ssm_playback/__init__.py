"""ssm_playback: bags back onto the graph (scripts/bag play) and the controller replayed on recorded frames (scripts/replay)."""
