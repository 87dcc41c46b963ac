"""The host's GUI: a local web page served by the host node (``gui:=true``).

``fg_nodes.gui.margin`` is the live stability margin (the sequencer's own check),
``fg_nodes.gui.hub`` the thread-safe state between the node and the web server,
``fg_nodes.gui.bridge`` the node side (parameter services, topics, Trigger calls),
``fg_nodes.gui.server`` the ASGI app (Starlette, served by uvicorn in a thread) and
``fg_nodes/gui/static`` the page (plain HTML, CSS and JavaScript, no build step).
"""
