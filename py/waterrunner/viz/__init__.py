"""Seeing what the robot does.

- :class:`SideView`: the side-view frame behind ``render_mode="rgb_array"`` (needs nothing
  beyond the package).
- :mod:`waterrunner.viz.recording`: Rerun recordings of episodes, to ``.rrd`` or live
  (:func:`~waterrunner.viz.recording.record_episode`,
  :func:`~waterrunner.viz.recording.record_vector_episode`,
  :class:`~waterrunner.viz.recording.EpisodeRecorder`), and :mod:`waterrunner.viz.wrappers`:
  :class:`~waterrunner.viz.wrappers.RecordEpisodes`, a Gymnasium wrapper recording every n-th
  episode; one stream takes many episodes, each on its own timeline. Both need the ``viz``
  extra (``rerun-sdk``); import them from their modules.
- :mod:`waterrunner.viz.policies`: fixed gaits (``"trot@9"``) and SB3 model files as policies.

The robot's render state (``env.unwrapped.render_state()``: body pose and box, every leg's
linkage points O2, A, B, O4 and foot joint, the deflected pad polyline, the tail, the ground and
water forces at their points, the cavity states; world frame) is computed by the native core
when asked, never while stepping.
"""

from __future__ import annotations

from waterrunner.viz.side_view import SideView, rotation_matrix

__all__ = ["SideView", "rotation_matrix"]
