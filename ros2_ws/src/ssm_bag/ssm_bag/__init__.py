"""ssm_bag: read, write, check and repair ssm-sim's rosbag2 MCAP bags; no rclpy needed.

The public API for your own scripts (see ``ssm_bag.reader`` for an example)::

    from ssm_bag import open_bag, odometry, named_scalars, markers

Modules: ``reader`` (open_bag, Bag), ``arrays`` (numpy views of the topics), ``writer``
(BagWriter), ``gaps`` (stamp-grid counts), ``repair`` / ``repair_scan`` (recover a damaged
bag), ``errors`` (BagError and its subclasses), ``cli`` (scripts/bag).
"""
from ssm_bag.arrays import (JointStates, Markers, Odometry, joint_states, markers, named_scalars,
                            odometry)
from ssm_bag.errors import BagError, TopicNotFoundError
from ssm_bag.reader import Bag, bag_dir_of, open_bag

__all__ = ['Bag', 'BagError', 'open_bag', 'bag_dir_of', 'Odometry', 'odometry', 'JointStates',
           'joint_states', 'named_scalars', 'Markers', 'markers', 'TopicNotFoundError']
