"""The paper's controller [R] as a Python agent: parallel circumcenter, the
radar range never changed."""

from swarm_agent import controllers, run_agent

if __name__ == "__main__":
    run_agent(controllers.r)
