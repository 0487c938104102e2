"""ssm_common.msg_class: type names of bags and the topic table to rclpy classes."""
import pytest

from ssm_common.msg_class import message_class
from ssm_common.topics import TOPICS


def test_every_type_of_the_topic_table_resolves_to_its_class():
    for spec in TOPICS.values():
        cls = message_class(spec.msgtype)
        pkg, _, name = spec.msgtype.split('/')
        assert cls.__name__ == name and cls.__module__.startswith(pkg)


@pytest.mark.parametrize('bad', ['sensor_msgs/Image', 'Image', 'a/b/c/d'])
def test_a_name_of_the_wrong_form_is_refused(bad):
    with pytest.raises(ValueError, match='pkg/msg/Type'):
        message_class(bad)
