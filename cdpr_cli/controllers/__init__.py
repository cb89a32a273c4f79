"""Controllers: a name-keyed registry (:mod:`.registry`) and one module per controller.

Every controller's ``kernel`` has one signature::

    kernel(user, gains, belief, com, pose, vel, ref_pose, ref_vel, ref_acc, s_out, U_out, a, R)

It writes the wrench ``U_out`` (n,) (N, N m, world frame) the cables must make, computed
with the controller's model ``belief`` (a :class:`~cdpr_cli.plant.base.Plant`) and its
believed centre of mass ``com`` (3,) (platform frame, m), for the measured ``pose``/``vel``
and the reference ``ref_*``; ``s_out`` receives a sliding surface (zeros when there is
none), ``a`` the commanded pose acceleration, ``R`` (3, 3) is scratch. ``gains`` is what
the module's ``setup(plan)`` returns; ``user`` is a plugin's function (built-ins ignore it).
"""
