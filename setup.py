"""Packages and data the wheel carries; everything else is in pyproject.toml.

The playbook (``plays/``, at the top of the source tree where the project keeps it) is installed as the data
package ``playbook_agent.book``, so a non-editable install finds the default playbook too
(``playbook_agent.team.DEFAULT_PLAYBOOK``)."""

from setuptools import find_namespace_packages, setup

_CODE = ["sslenv*", "playbook_agent*", "learners*", "experiments*"]

setup(
    packages=[*find_namespace_packages(include=_CODE), "playbook_agent.book"],
    package_dir={"playbook_agent.book": "plays"},
)
