# This file is part of sportpose. Imports a BVH that `sportpose fit --bvh` wrote into an empty Blender scene and
# prints what a test compares with the reconstruction: the frame range, the frame rate and every bone's head in
# world coordinates at the frames asked for. Run it in background mode:
#   blender -b --factory-startup --python-exit-code 1 --python-expr \
#     "import sys; sys.argv = ['', 'p1.bvh', '1', '25']; exec(open('doc/blender/import_bvh.py').read())"
# Blender's importer maps BVH Y up to its Z up (axis_up='Y', axis_forward='-Z'), so a Blender point is
# (x, y, z) = (bvh x, -bvh z, bvh y) = 100 * the sportpose world point, in centimetres.
import builtins
import sys

import bpy

# Debian 12's Blender 3.4.1 runs on Python 3.11, which removed the 'U' open mode that its BVH importer still asks
# for (io_anim_bvh/import_bvh.py: open(file_path, 'rU')); universal newlines are the default anyway.
_open = builtins.open


def _open_without_u(file, mode='r', *args, **kwargs):
    return _open(file, mode.replace('U', '') if isinstance(mode, str) else mode, *args, **kwargs)


builtins.open = _open_without_u

path = sys.argv[1]
frames = [int(f) for f in sys.argv[2:]]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=1, use_fps_scale=False,
                        update_scene_fps=True, update_scene_duration=True, rotate_mode='NATIVE',
                        axis_forward='-Z', axis_up='Y')
scene = bpy.context.scene
armature = bpy.context.object
# The animation's own range: the importer only ever lengthens the scene's (a factory scene ends at 250).
first, last = armature.animation_data.action.frame_range
print("SPORTPOSE range %d %d fps %.6f" % (first, last, scene.render.fps / scene.render.fps_base))
for frame in frames:
    scene.frame_set(frame)
    for bone in armature.pose.bones:
        head = armature.matrix_world @ bone.head
        print("SPORTPOSE joint %d %s %.6f %.6f %.6f" % (frame, bone.name, head.x, head.y, head.z))
