# The shorter AFD phase of issue 27 over config/fdd.yaml (closed_loop --params, campaign --fdd-params,
# run_graph --params): the sequential window and the steady settle (rov_fdd/afd_timing.py; numbers in
# fdd.yaml afd_timing). The supervisor node takes the steady settle's velocity from each residual sample.
/**:
  ros__parameters:
    afd_timing:
      window: sequential  # chosen: stop the injection once two check points agree
      settle: steady      # chosen: start it once the vehicle is steady
