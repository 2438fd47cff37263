"""sigframe's built-in plugins, installed as the ``sigframe_plugins`` package.

Each sub-package is one component kind and registers itself through the
``sigframe`` entry-point group, exactly as a third-party plugin does.
"""
