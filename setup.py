"""ament_python package walker_ros: executables land in lib/walker_ros/, where `ros2 run` looks."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "walker_ros"

EXECUTABLES = {
    "walker_gait": "walker_ros.cli.gait:main",
    "walker_sim": "walker_ros.cli.sim:main",
    "walker_push": "walker_ros.cli.push:main",
    "walker_bag": "walker_ros.cli.bag:main",
    "walker_analyze": "walker_ros.cli.analyze:main",
    "walker_sweep": "walker_ros.cli.sweep:main",
    "walker_replay": "walker_ros.cli.replay:main",
    "walker_stack": "walker_ros.cli.stack:main",
    "walker_stack_params": "walker_ros.cli.stack_params:main",
    "walker_param": "walker_ros.cli.param:main",
    "walker_docs": "walker_ros.cli.docs:main",
    "sim_node": "walker_ros.ros.nodes.sim_node:main",
    "slope_estimator_node": "walker_ros.ros.nodes.slope_estimator_node:main",
    "dclf_controller_node": "walker_ros.ros.nodes.dclf_controller_node:main",
    "swing_controller_node": "walker_ros.ros.nodes.swing_controller_node:main",
    "gait_supervisor_node": "walker_ros.ros.nodes.gait_supervisor_node:main",
    "recorder_node": "walker_ros.ros.nodes.recorder_node:main",
    "walker_view": "walker_ros.ros.nodes.view_node:main",
    "walker_container": "walker_ros.ros.container:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (
            f"share/{PACKAGE}/config",
            glob("config/*.yaml") + glob("config/*.xml") + glob("config/*.rviz"),
        ),
        (f"share/{PACKAGE}/config/foxglove", glob("config/foxglove/*.json")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/config/scenarios", glob("config/scenarios/*.yaml")),
    ],
    install_requires=["setuptools"],
    # `colcon test` runs pytest (not unittest) when the package declares it as a test dependency
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    maintainer="walker_ros developers",
    maintainer_email="walker-ros@example.com",
    description="Simplest-walker simulator and DCLF control stack for ROS 2",
    license="Apache-2.0",
    entry_points={"console_scripts": [f"{k} = {v}" for k, v in EXECUTABLES.items()]},
)
