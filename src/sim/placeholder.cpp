// placeholder so the target configures; replaced by the experiment runner.
namespace pevsched {}
