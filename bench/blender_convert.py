# Blender side of bench/convert_bench: import a VRML97 file with Blender's X3D/VRML importer and
# export glTF, as a user converting by hand would. Run: blender -b -P blender_convert.py -- IN OUT
import builtins
import sys

import bpy

# Blender 3.4's importer opens files with mode 'rU', which Python 3.11 rejects.
_open = builtins.open


def _compat_open(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _compat_open
argv = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.x3d(filepath=argv[0])
bpy.ops.export_scene.gltf(filepath=argv[1], export_format="GLB")
