' Cell demo: definitions shared by every program file of the project
#define VACUUM 10                ' output: the gripper's vacuum
#define PART_PRESENT 8           ' input: a part waits at the pickup
#define FEED_REQUEST 3           ' memory bit: the robot asks the feeder for a part
#define PARTS 6
#define ER_NO_PART 8001
#define MM(x) FmtStr$((x), "0.0")

Global Integer gPicked
Global Integer gFed
Global Boolean gStop
