"""ssm_view: watching ssm-sim in Foxglove (live view node, layout)."""
