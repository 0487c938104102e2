"""colcon test entry: the package imports (the project's suite lives in tests/)."""


def test_import():
    import ssm_camera  # noqa: F401
