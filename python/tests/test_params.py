"""An [[agent]]'s params: SWARM_PARAMS's JSON object, typed as written."""

import unittest

from swarm_agent import AgentParamsError, read_params


class ParamsTest(unittest.TestCase):
    def test_the_orchestrators_object_reads_back_typed(self):
        params = read_params({"SWARM_PARAMS": '{"gain":2.0,"k":3,"mode":"flock","on":true,"big":1e300}'})
        self.assertEqual(params, {"gain": 2.0, "k": 3, "mode": "flock", "on": True, "big": 1e300})
        self.assertIsInstance(params["gain"], float)
        self.assertIsInstance(params["k"], int)
        self.assertEqual(read_params({}), {})
        self.assertEqual(read_params({"SWARM_PARAMS": "{}"}), {})

    def test_anything_else_is_refused_naming_it(self):
        for text, needle in (
            ("[1]", "not a JSON object"),
            ("{", "not JSON"),
            ('{"k": [1]}', "'k' is list"),
            ('{"k": null}', "'k' is NoneType"),
        ):
            with self.assertRaisesRegex(AgentParamsError, needle):
                read_params({"SWARM_PARAMS": text})


if __name__ == "__main__":
    unittest.main()
