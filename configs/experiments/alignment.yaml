# The thesis' force-guided alignment (section 5), common to both controllers.
# Read by fg_nodes.graphs.alignment (fg experiment / fg launch / alignment.launch.py)
# before alignment_<controller>.yaml. Board defaults (configs/schema/<board>.yaml)
# are the thesis' defaults; this file holds what the experiment sets on top.
/**:
  ros__parameters:
    use_sim_time: true
