"""The run's task: SWARM_TASK's JSON object, a dict with its kind."""

import unittest

from swarm_agent import AgentParamsError, read_task


class TaskTest(unittest.TestCase):
    def test_the_orchestrators_object_reads_back_and_unset_is_the_rendezvous(self):
        task = read_task({"SWARM_TASK": '{"kind":"flocking","spacing_km":5.0,"migration_km_s":[0.05,0.0,0.0]}'})
        self.assertEqual(task, {"kind": "flocking", "spacing_km": 5.0, "migration_km_s": [0.05, 0.0, 0.0]})
        self.assertEqual(read_task({}), {"kind": "rendezvous"})
        self.assertEqual(read_task({"SWARM_TASK": '{"kind":"rendezvous"}'}), {"kind": "rendezvous"})

    def test_anything_else_is_refused_naming_it(self):
        for text, needle in (("{", "not JSON"), ("[1]", "with a kind"), ('{"k": 1}', "with a kind")):
            with self.assertRaisesRegex(AgentParamsError, needle):
                read_task({"SWARM_TASK": text})


if __name__ == "__main__":
    unittest.main()
