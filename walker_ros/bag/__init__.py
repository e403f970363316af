"""rosbag2 bags with MCAP storage: schemas, the crash-safe writer, metadata.yaml, repair."""
