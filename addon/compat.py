"""Every Blender version gate of the add-on, in one place.

Actions changed twice: 4.4 introduced slotted actions (slots, layers, strips,
channelbags) and kept ``Action.fcurves`` as a proxy for the first slot; 5.0 removed
``Action.fcurves``, ``Action.groups`` and ``Action.id_root``. The sequencer changed too:
4.4 renamed ``sequences``/``SoundSequence`` to ``strips``/``SoundStrip`` (``sequences``
deprecated), 5.0 removed ``sequences``, and 5.1 deprecated ``animation_offset_start`` for
``content_trim_start``. Nothing outside this module touches those APIs or
``bpy.app.version``.
"""

import bpy

#: Slotted actions (4.4+).
HAS_SLOTS = bpy.app.version >= (4, 4, 0)
#: ``channelbag.fcurves.new(..., group_name=...)`` (5.0+).
FCURVE_NEW_HAS_GROUP_NAME = bpy.app.version >= (5, 0, 0)
#: ``sequence_editor.strips``/``strips_all`` (4.4+; ``sequences`` before, gone in 5.0).
HAS_STRIPS = bpy.app.version >= (4, 4, 0)
#: ``strip.content_trim_start`` replaces ``animation_offset_start`` (5.1+).
HAS_CONTENT_TRIM = bpy.app.version >= (5, 1, 0)


def all_strips_attr():
    """The name of the sequence editor's collection of every strip (meta strips' too)."""
    return "strips_all" if HAS_STRIPS else "sequences_all"


def sound_strips(scene):
    """The scene's sound strips (inside meta strips too), in the sequencer's order."""
    ed = scene.sequence_editor
    if ed is None:
        return []
    return [s for s in getattr(ed, all_strips_attr()) if s.type == "SOUND"]


def new_sound_strip(scene, name, path, frame_start, channel=1):
    """A sound strip of ``path`` at ``frame_start`` (raises RuntimeError in a Blender
    built without audio, as the bpy module from PyPI is)."""
    ed = scene.sequence_editor or scene.sequence_editor_create()
    strips = ed.strips if HAS_STRIPS else ed.sequences
    return strips.new_sound(name, path, channel, frame_start)


def strip_content_start(strip):
    """Frames cut off the start of the strip's content (its hard trim)."""
    if HAS_CONTENT_TRIM:
        return float(strip.content_trim_start)
    return float(getattr(strip, "animation_offset_start", 0.0))


def strip_retimed(strip):
    """Why the strip does not play its sound at speed 1, or None: a speed factor, more
    retiming keys than the two ends, or a sound offset (audio time then no longer maps
    linearly, or not by frame_start alone, to scene frames)."""
    speed = getattr(strip, "speed_factor", 1.0)
    if abs(speed - 1.0) > 1e-9:
        return f"it plays at speed {speed:g}"
    keys = getattr(strip, "retiming_keys", None)
    if keys is not None and len(keys) > 2:
        return f"it has {len(keys)} retiming keys"
    offset = getattr(strip, "sound_offset", 0.0)
    if abs(offset) > 1e-9:
        return f"its sound is offset by {offset:g} s"
    return None


def _object_slot(action, obj=None):
    """The slot of ``action`` that animates ``obj``: the one assigned to it when the
    action is the object's, else the first slot for objects (or of unspecified type).
    Slot names differ by version and importer ("Slot", "OBSlot"...): never assume one."""
    if obj is not None and obj.animation_data is not None:
        ad = obj.animation_data
        if ad.action == action and ad.action_slot is not None:
            return ad.action_slot
    for slot in action.slots:
        if slot.target_id_type in {"OBJECT", "UNSPECIFIED"}:
            return slot
    return None


def _channelbag(action, slot):
    for layer in action.layers:
        for strip in layer.strips:
            if strip.type == "KEYFRAME":
                bag = strip.channelbag(slot)
                if bag is not None:
                    return bag
    return None


def action_fcurves(action, obj=None):
    """The F-curves of ``action`` that animate ``obj`` (an empty list if none)."""
    if action is None:
        return []
    if not HAS_SLOTS:
        return list(action.fcurves)
    slot = _object_slot(action, obj)
    if slot is None:
        return []
    bag = _channelbag(action, slot)
    return list(bag.fcurves) if bag is not None else []


class ActionAssignment:
    """What an object was animated by (action and slot), so that it can be restored
    exactly after we temporarily evaluate another action on it."""

    def __init__(self, obj):
        self.obj = obj
        ad = obj.animation_data
        self.had_animdata = ad is not None
        self.action = ad.action if ad is not None else None
        self.slot_handle = ad.action_slot_handle if (ad is not None and HAS_SLOTS) else None

    def restore(self):
        ad = self.obj.animation_data
        if ad is None:
            if not self.had_animdata:
                return
            ad = self.obj.animation_data_create()
        ad.action = self.action
        if HAS_SLOTS and self.action is not None and self.slot_handle is not None:
            for slot in self.action.slots:
                if slot.handle == self.slot_handle:
                    ad.action_slot = slot
                    break
        if not self.had_animdata and self.action is None:
            self.obj.animation_data_clear()


def assign_action(obj, action):
    """Animates ``obj`` with ``action`` (and the matching slot from 4.4 on)."""
    ad = obj.animation_data or obj.animation_data_create()
    ad.action = action
    if HAS_SLOTS and action is not None:
        slot = _object_slot(action, obj)
        if slot is not None and ad.action_slot != slot:
            ad.action_slot = slot


class ActionWriter:
    """Creates F-curves on a NEW action for one object, grouped by bone."""

    def __init__(self, obj, name):
        self.action = bpy.data.actions.new(name)
        self.obj = obj
        self._bag = None
        if HAS_SLOTS:
            slot = self.action.slots.new(id_type="OBJECT", name=obj.name)
            self._slot = slot
            layer = self.action.layers[0] if self.action.layers else self.action.layers.new("Layer")
            strip = layer.strips[0] if layer.strips else layer.strips.new(type="KEYFRAME")
            self._bag = strip.channelbag(slot, ensure=True)

    def fcurve(self, data_path, index, group=""):
        """A new F-curve, in the group ``group`` (a bone name) unless it is empty."""
        if not HAS_SLOTS:
            if group:
                return self.action.fcurves.new(data_path, index=index, action_group=group)
            return self.action.fcurves.new(data_path, index=index)
        if FCURVE_NEW_HAS_GROUP_NAME and group:
            return self._bag.fcurves.new(data_path, index=index, group_name=group)
        fc = self._bag.fcurves.new(data_path, index=index)
        if group:
            fc.group = self._bag.groups.get(group) or self._bag.groups.new(group)
        return fc

    def discard(self):
        """Removes the new action again (a failed or cancelled run leaves nothing)."""
        bpy.data.actions.remove(self.action)

    def assign(self):
        """Makes the new action the object's active one, on its own slot."""
        ad = self.obj.animation_data or self.obj.animation_data_create()
        ad.action = self.action
        if HAS_SLOTS:
            ad.action_slot = self._slot


def push_to_nla(obj, action, original, name, original_name):
    """Puts ``action`` on a strip of a new NLA track named ``name``, above a track
    ``original_name`` holding ``original``; the object's active action is cleared so that
    the NLA plays. Returns the tracks made (bottom first)."""
    ad = obj.animation_data or obj.animation_data_create()
    made = []
    for track_name, act in ((original_name, original), (name, action)):
        track = ad.nla_tracks.new()
        track.name = track_name
        strip = track.strips.new(act.name, int(act.frame_range[0]), act)
        if HAS_SLOTS:
            slot = _object_slot(act, obj)
            if slot is not None and strip.action_slot != slot:
                strip.action_slot = slot
        made.append(track)
    ad.action = None
    return made


def remove_nla_tracks_of(obj, action, name=None):
    """Removes the object's NLA tracks (named ``name``, if given) all of whose strips
    play ``action``."""
    ad = obj.animation_data
    if ad is None:
        return
    for track in list(ad.nla_tracks):
        if name is not None and track.name != name:
            continue
        if track.strips and all(s.action == action for s in track.strips):
            ad.nla_tracks.remove(track)
