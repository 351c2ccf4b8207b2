//! Waiting for an operator's instruction (for example which door to take).

use std::time::Duration;

use executive::{LeafContext, LeafError, NodeModel, Registry, RegistryError, Seconds};
use interfaces::service::call;
use interfaces::{CallError, OperatorMessage, codec};

use crate::error::SkillError;

/// Registers `WaitForInstruction`.
pub fn register(registry: &mut Registry) -> Result<(), RegistryError> {
    registry.register_async(
        NodeModel::action("WaitForInstruction")
            .describe(
                "Ask the operator on mantis/<robot>/operator/<topic> and wait for the answer \
                 (a query answered at once, or a message published later).",
            )
            .input::<String>("topic", "the operator topic")
            .input_default::<String>("question", "", "what the robot asks")
            .input_default::<Seconds>(
                "timeout_s",
                "60",
                "how long to wait, seconds of the tree clock",
            )
            .output::<String>("answer", "what the operator said"),
        wait_for_instruction,
    )?;
    Ok(())
}

async fn wait_for_instruction(ctx: LeafContext) -> Result<(), LeafError> {
    let topic: String = ctx.input("topic")?;
    let question: String = ctx.input("question")?;
    let Seconds(timeout) = ctx.input::<Seconds>("timeout_s")?;
    let link = ctx.resource::<crate::RobotLink>()?.clone();
    let key = link.keys().operator(&topic);
    // Listen before asking, so an answer published right after the question is not missed.
    let subscriber = link
        .session()
        .declare_subscriber(key.clone())
        .await
        .map_err(|e| SkillError::Task(format!("cannot listen on `{key}`: {e}")))?;
    let ask = OperatorMessage {
        from: "robot".into(),
        text: question,
    };
    match call::<_, OperatorMessage>(link.session(), &key, &ask, link.timeouts().state).await {
        Ok(answer) => {
            ctx.output("answer", answer.text)?;
            return Ok(());
        }
        Err(CallError::NoService { .. }) => {}
        Err(e) => {
            return Err(SkillError::Call {
                what: "the operator",
                source: e,
            }
            .into());
        }
    }
    let until = ctx.now().saturating_add(timeout);
    loop {
        while let Ok(Some(sample)) = subscriber.try_recv() {
            if let Ok(msg) = codec::decode_zbytes::<OperatorMessage>(sample.payload())
                && msg.from != "robot"
            {
                ctx.output("answer", msg.text)?;
                return Ok(());
            }
        }
        if ctx.now() >= until {
            return Err(SkillError::Task(format!(
                "no instruction on `{key}` within {} s",
                timeout.as_secs_f64()
            ))
            .into());
        }
        ctx.sleep(Duration::from_millis(100)).await;
    }
}
