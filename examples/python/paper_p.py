"""The paper's controller [P] as a Python agent: parallel circumcenter with
the adaptive radar range. Run it for robot 3 with, in a scenario file:

    [[agent]]
    id = 3
    command = ["python3", "paper_p.py"]
"""

from swarm_agent import controllers, run_agent

if __name__ == "__main__":
    run_agent(controllers.p)
