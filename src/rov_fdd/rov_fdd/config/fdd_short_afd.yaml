# The shorter AFD phase of issue 27 over config/fdd.yaml (closed_loop --params, campaign --fdd-params):
# the sequential window and the steady settle (rov_fdd/afd_timing.py; numbers in fdd.yaml afd_timing).
# The node graph has the sequential window only (run_graph --params with `window: sequential`): the
# supervisor node refuses `settle: steady`, for it has no velocity input yet.
/**:
  ros__parameters:
    afd_timing:
      window: sequential  # chosen: stop the injection once two check points agree
      settle: steady      # chosen: start it once the vehicle is steady
