"""Sub-commands of the ``pinprbm`` command line, one module each (see :mod:`pinprbm.cli`)."""
