"""onbeat: re-time any rigged character's action onto the beats of a rhythmic motion.

A thin Blender layer (settings, panel, operator, bulk reading and writing of animation);
every numeric stage (rhythm, feature points, matching, re-timing) runs in the native
module ``onbeat_native`` shipped as a wheel with this extension.
"""

from . import operators, props, ui

_modules = (props, operators, ui)


def register():
    for m in _modules:
        m.register()


def unregister():
    for m in reversed(_modules):
        m.unregister()
