"""``python -m vffs_mj.cli``: the ``vffs`` command."""

from . import main_entry

main_entry()
